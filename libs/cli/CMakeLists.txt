# rdip::cli — the command line that rdip's binaries (rdip, rdip-lab) and the services share, for
# CLI11: exit statuses and one-line errors (cli.h), the deployed sensing path's options
# (deployed_path.h), files written whole or not at all (output_file.h), the TQC options declared
# once for rdip train, the learner and the plane's launcher (tqc_options.h), the environment options
# declared once for rdip train, the workers and the launcher (env_options.h), checks of one
# option against another (option_pairs.h).
add_library(rdip_cli output_file.cpp tqc_options.cpp env_options.cpp)
add_library(rdip::cli ALIAS rdip_cli)
target_include_directories(rdip_cli PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_cli PUBLIC rdip::tqc rdip::env rdip::estimation rdip::core CLI11::CLI11)

rdip_add_test(cli_test SOURCES tqc_options_test.cpp env_options_test.cpp LIBS rdip::cli rdip::test_util)
