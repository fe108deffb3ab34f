# rdip — the command-line binary: one file per subcommand (sim_command.cpp, ...), added to the
# CLI11 app in main.cpp. The research tools are rdip-lab's (services/rdip_lab).
add_library(rdip_cli_io STATIC input_csv.cpp)
target_include_directories(rdip_cli_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_cli_io PUBLIC rdip::model rdip::core)

# What the plane's launcher tells the learner (plane_argv.h), for rdip and tests/plane_argv_test.cpp.
add_library(rdip_plane_argv STATIC plane_argv.cpp)
target_include_directories(rdip_plane_argv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_plane_argv PUBLIC rdip::cli rdip::cli_tqc rdip::tqc rdip::policy_controller PRIVATE rdip::core)

add_executable(rdip main.cpp sim_command.cpp train_command.cpp train_args.cpp evaluate_command.cpp
                    monitor.cpp monitor_command.cpp plane_launcher.cpp record_command.cpp
                    identify_command.cpp validate_command.cpp gnuplot.cpp export_onnx_command.cpp evaluation_files.cpp
                    make_policy_command.cpp make_policy_plane.cpp make_policy_view.cpp security_command.cpp)
target_link_libraries(rdip PRIVATE rdip_cli_io rdip_plane_argv rdip::cli rdip::cli_tqc rdip::model rdip::trainer rdip::eval CLI11::CLI11
                                   rdip::bus rdip::idl_train_fastdds rdip::idl_health_fastdds
                                   rdip::cyclone rdip::idl_rt_cyclone rdip::sysid rdip::policy_onnx rdip::planned rdip::recipe rdip::security rdip::json)
# `rdip train --workers` (plane_launcher.cpp) starts these from beside rdip's build folder.
add_dependencies(rdip replay_buffer learner sim_worker)

rdip_add_test(input_csv_test SOURCES input_csv_test.cpp LIBS rdip_cli_io)
