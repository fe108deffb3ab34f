# rdip-lab — the research bench (docs/research_tools.md): demos, distill, finetune, one file per
# subcommand, added to the CLI11 app in main.cpp, as in rdip.
add_executable(rdip_lab main.cpp demos_command.cpp distill_command.cpp finetune_command.cpp finetune_shac.cpp)
set_target_properties(rdip_lab PROPERTIES OUTPUT_NAME rdip-lab)
target_link_libraries(rdip_lab PRIVATE rdip::cli rdip::cli_tqc rdip::trainer rdip::eval rdip::teacher rdip::es rdip::apg rdip::tqc
                                       rdip::policy_controller rdip::policy rdip::core CLI11::CLI11)
