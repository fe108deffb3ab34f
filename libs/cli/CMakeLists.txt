# rdip::cli — the command line that rdip's binaries (rdip, rdip-lab) and the services share, for
# CLI11: exit statuses and one-line errors (cli.h), files written whole or not at all
# (output_file.h), checks of one option against another (option_pairs.h), the DDS-Security
# options (security_options.h), the deployed controller's catch (catch_options.h), the deployed
# sensing path (deployed_path.h) and the environment options declared once for rdip train, the
# workers and the launcher (env_options.h). Every binary may link it: no training algorithm.
add_library(rdip_cli output_file.cpp env_options.cpp)
add_library(rdip::cli ALIAS rdip_cli)
target_include_directories(rdip_cli PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_cli PUBLIC rdip::policy_controller rdip::env rdip::estimation rdip::security rdip::model rdip::core
                               CLI11::CLI11)

# rdip::cli_tqc — the TQC options declared once for rdip train, the learner and the plane's
# launcher (tqc_options.h): for the binaries that train.
add_library(rdip_cli_tqc tqc_options.cpp)
add_library(rdip::cli_tqc ALIAS rdip_cli_tqc)
target_link_libraries(rdip_cli_tqc PUBLIC rdip::cli rdip::tqc)

rdip_add_test(cli_test SOURCES tqc_options_test.cpp env_options_test.cpp LIBS rdip::cli rdip::cli_tqc rdip::test_util)
