# Cross-cutting tests (end-to-end runs of the binaries) live here; unit tests sit beside the code.
# The lock busy_processes: the tests that start several busy processes at once (the training
# plane's, the 1 kHz recordings', the shipped policy's 60 s scenario) run one at a time; two of
# them together overload a 2-core machine and the recordings miss their timing checks.
# The lock cpu_heavy: the shipped policy's 60 s scenarios (their quiet checks at every hold) never
# beside a test that keeps both cores busy in one process (make-policy's and the recipe's tiny
# runs); beside training and make-policy EP3's u std went over its 1 rad/s² (session 25).
if(NOT RDIP_BUILD_TESTS)
  return()
endif()

# Shared by the end-to-end tests: run a binary, capture its exit code, stdout and stderr.
add_library(rdip_test_util STATIC test_util/run_command.cpp test_util/fastdds_shm.cpp)
add_library(rdip::test_util ALIAS rdip_test_util)
target_include_directories(rdip_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# `rdip sim` end to end: the real binary, checked against model::simulate in-process.
rdip_add_test(sim_cli_test SOURCES sim_cli_test.cpp LIBS rdip::test_util rdip::model)
target_compile_definitions(sim_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_VERSION="${PROJECT_VERSION}"
  RDIP_SERVICES="$<TARGET_FILE:controller>,$<TARGET_FILE:hardware_bridge>,$<TARGET_FILE:learner>,$<TARGET_FILE:replay_buffer>,$<TARGET_FILE:scenario_runner>,$<TARGET_FILE:sim_worker>,$<TARGET_FILE:virtual_rig>")
add_dependencies(sim_cli_test rdip controller hardware_bridge learner replay_buffer scenario_runner sim_worker virtual_rig)

# The face: rdip's commands, rdip-lab's, and the pointer from one to the other (issue 25).
rdip_add_test(face_cli_test SOURCES face_cli_test.cpp LIBS rdip::test_util)
target_compile_definitions(face_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_LAB_BIN="$<TARGET_FILE:rdip_lab>")
add_dependencies(face_cli_test rdip rdip_lab)

# The launcher's argv for the learner against the learner's parser (options defined once).
rdip_add_test(plane_argv_test SOURCES plane_argv_test.cpp LIBS rdip_plane_argv rdip_learner_lib rdip::cli rdip::cli_tqc)

# `rdip train --local` end to end: train, checkpoint, SIGTERM, resume, bad input.
rdip_add_test(train_cli_test SOURCES train_cli_test.cpp LIBS rdip::test_util rdip::policy TIMEOUT 300)
target_compile_definitions(train_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(train_cli_test rdip)

# The real-time plane end to end (issue 5): the real virtual_rig, hardware_bridge, controller and
# scenario_runner over UDP and Cyclone DDS on loopback (domains 70..79). Under busy_processes: in a
# clean-clone CI run beside the other busy tests the bridge once tripped on arm speed 2 ms into
# the EP3 scenario (its loop's longest period 3.8 ms); alone it passes.
add_library(rdip_rt_test_util STATIC rt_process.cpp)
target_include_directories(rdip_rt_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_rt_test_util PUBLIC rdip::security)
target_compile_definitions(rdip_rt_test_util PRIVATE RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>")
rdip_add_test(rt_bridge_test SOURCES rt_bridge_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::cyclone rdip::rig_protocol rdip::env rdip::tqc TIMEOUT 120
  LABELS rt RESOURCE_LOCK busy_processes)
target_compile_definitions(rt_bridge_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>"
  RDIP_CONTROLLER="$<TARGET_FILE:controller>" RDIP_RUNNER="$<TARGET_FILE:scenario_runner>")
add_dependencies(rt_bridge_test virtual_rig hardware_bridge controller scenario_runner)
# Scenarios through the whole real-time chain (the shipped hold-and-recover scenarios, the
# runner's placement of a virtual rig): domains 75, 78, 79.
rdip_add_test(rt_scenario_test SOURCES rt_scenario_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::policy TIMEOUT 180 LABELS rt RESOURCE_LOCK busy_processes)
target_compile_definitions(rt_scenario_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>"
  RDIP_CONTROLLER="$<TARGET_FILE:controller>" RDIP_RUNNER="$<TARGET_FILE:scenario_runner>")
add_dependencies(rt_scenario_test virtual_rig hardware_bridge controller scenario_runner)
rdip_add_test(rt_cross_vendor_test SOURCES rt_cross_vendor_test.cpp
  LIBS rdip_rt_test_util rdip::idl_rt_fastdds rdip::bus TIMEOUT 60)
target_compile_definitions(rt_cross_vendor_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>"
  RDIP_CONTROLLER="$<TARGET_FILE:controller>")
add_dependencies(rt_cross_vendor_test virtual_rig hardware_bridge controller)

# `rdip record` end to end (issue 6): excitation programs through the real hardware_bridge and
# virtual_rig, recordings read back with libs/sysid (domains 80..83, UDP ports 6300..6331).
rdip_add_test(record_cli_test SOURCES record_cli_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::sysid TIMEOUT 120 LABELS rt RESOURCE_LOCK busy_processes)
target_compile_definitions(record_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>")
add_dependencies(record_cli_test rdip virtual_rig hardware_bridge)

# The DDS training plane end to end (issue 4): rdip train --workers, rdip monitor and the
# services' binaries; domains 20-22 and 24.
rdip_add_test(plane_e2e_test SOURCES plane_e2e_test.cpp
              LIBS rdip::test_util rdip::bus rdip::idl_train_fastdds TIMEOUT 400 LABELS dds
              RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_e2e_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_BUFFER="$<TARGET_FILE:replay_buffer>" RDIP_LEARNER="$<TARGET_FILE:learner>"
  RDIP_WORKER="$<TARGET_FILE:sim_worker>")
add_dependencies(plane_e2e_test rdip replay_buffer learner sim_worker)
# The buffer and the learner against the test as their other side (domains 21, 24).
rdip_add_test(plane_buffer_test SOURCES plane_buffer_test.cpp
              LIBS rdip::test_util rdip::bus rdip::idl_train_fastdds TIMEOUT 300 LABELS dds
              RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_buffer_test PRIVATE RDIP_BUFFER="$<TARGET_FILE:replay_buffer>"
  RDIP_LEARNER="$<TARGET_FILE:learner>")
add_dependencies(plane_buffer_test replay_buffer learner)

# A killed service loses nothing (issue 27): the buffer killed under full ingest, a worker killed
# inside `rdip train` (domains 160-161).
rdip_add_test(plane_durability_test SOURCES plane_durability_test.cpp
              LIBS rdip::test_util rdip_rt_test_util rdip::bus rdip::idl_train_fastdds TIMEOUT 600 LABELS dds
              RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_durability_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_BUFFER="$<TARGET_FILE:replay_buffer>" RDIP_WORKER="$<TARGET_FILE:sim_worker>")
add_dependencies(plane_durability_test rdip replay_buffer learner sim_worker)

# Bounds before allocation (issue 27): every size-taking option refuses an absurd value, exit 2.
rdip_add_test(size_bounds_cli_test SOURCES size_bounds_cli_test.cpp LIBS rdip::test_util)
target_compile_definitions(size_bounds_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_LAB_BIN="$<TARGET_FILE:rdip_lab>"
                                                     RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(size_bounds_cli_test rdip rdip_lab)

# `rdip evaluate` end to end: report files, bar check, bad input.
rdip_add_test(evaluate_cli_test SOURCES evaluate_cli_test.cpp LIBS rdip::test_util rdip::policy nlohmann_json::nlohmann_json)
target_compile_definitions(evaluate_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(evaluate_cli_test rdip)

# The training plane across hosts on one machine (issue 4): network namespaces as hosts (learner
# and buffer in one, a worker in each of two others) joined through the Fast DDS discovery server;
# a worker host's link goes down and up. Needs root for `ip netns`; skipped (and says why) where
# the machine does not permit it. Domain 23.
rdip_add_test(plane_netns_test SOURCES plane_netns_test.cpp LIBS rdip::test_util TIMEOUT 240 LABELS dds
              RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_netns_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_BUFFER="$<TARGET_FILE:replay_buffer>" RDIP_LEARNER="$<TARGET_FILE:learner>"
  RDIP_WORKER="$<TARGET_FILE:sim_worker>")
add_dependencies(plane_netns_test rdip replay_buffer learner sim_worker)
# A secured pool across hosts without multicast or a discovery server, by --peers (issue 24;
# network namespaces as hosts, domain 25).
rdip_add_test(plane_netns_secure_test SOURCES plane_netns_secure_test.cpp LIBS rdip::test_util TIMEOUT 240 LABELS dds
              RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_netns_secure_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_BUFFER="$<TARGET_FILE:replay_buffer>" RDIP_LEARNER="$<TARGET_FILE:learner>"
  RDIP_WORKER="$<TARGET_FILE:sim_worker>")
add_dependencies(plane_netns_secure_test rdip replay_buffer learner sim_worker)

# System identification from in-process virtual-rig recordings (issue 6): least squares, the
# Ceres fit and the identifiability report against a perturbed plant.
rdip_add_test(sysid_identify_test SOURCES sysid_identify_test.cpp
              LIBS rdip::sysid rdip_virtual_rig_sim rdip::test_util TIMEOUT 300)
target_compile_definitions(sysid_identify_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(sysid_identify_test rdip)

# The shipped policy (issue 7): ONNX equality, the reduced matrix, and the paper's 60 s sequence
# through the real processes, deployed, alone and with planning at run time (domains 84-86, UDP
# ports 6340-6345).
rdip_add_test(shipped_policy_test SOURCES shipped_policy_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::policy_onnx rdip::policy TIMEOUT 240 LABELS rt
  RESOURCE_LOCK busy_processes cpu_heavy)
target_compile_definitions(shipped_policy_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>"
  RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>" RDIP_CONTROLLER="$<TARGET_FILE:controller>"
  RDIP_RUNNER="$<TARGET_FILE:scenario_runner>")
add_dependencies(shipped_policy_test rdip virtual_rig hardware_bridge controller scenario_runner)

# `rdip-lab demos` (the MPPI teacher) and `rdip train --local --demos`.
rdip_add_test(demos_cli_test SOURCES demos_cli_test.cpp LIBS rdip::test_util rdip::trainer TIMEOUT 300)
target_compile_definitions(demos_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>" RDIP_LAB_BIN="$<TARGET_FILE:rdip_lab>"
                                                 RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(demos_cli_test rdip rdip_lab)

# The distillation recipes (scripts/distill_*.sh) against a stub rdip: the shipped chain's calls
# (tests/golden/distill_calls.txt), bad input, a failed labelling process.
rdip_add_test(distill_scripts_test SOURCES distill_scripts_test.cpp LIBS rdip::test_util)

# `rdip-lab finetune` (evolution strategies on the closed-loop return): its files, resume, bad input.
rdip_add_test(finetune_cli_test SOURCES finetune_cli_test.cpp LIBS rdip::test_util rdip::policy)
target_compile_definitions(finetune_cli_test PRIVATE RDIP_LAB_BIN="$<TARGET_FILE:rdip_lab>" RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(finetune_cli_test rdip_lab)

# `rdip make-policy` (issue 28) on a tiny recipe: the stages in order, the files, a resume from
# inside the DAgger stage equal to the uninterrupted run, bad input.
rdip_add_test(make_policy_cli_test SOURCES make_policy_cli_test.cpp LIBS rdip::test_util rdip_rt_test_util TIMEOUT 600
  RESOURCE_LOCK cpu_heavy)
target_compile_definitions(make_policy_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(make_policy_cli_test rdip)

# The layering's walls (issue 25): no library includes a service, only libs/bus and libs/cyclone
# see DDS, no service includes another's files (scripts/check_walls.sh), on the tree and on a
# copy with a deliberate violation of each kind.
add_test(NAME WallsCheck COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/walls_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(WallsCheck PROPERTIES TIMEOUT 120)

# The README's map (docs/dependencies.dot and .png) is the build's own graph of targets
# (scripts/dependency_graph.sh, from CMake's --graphviz): fails when a link changed and the
# picture was not drawn again.
add_test(NAME DependencyGraph COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/dependency_graph.sh --check)
set_tests_properties(DependencyGraph PROPERTIES TIMEOUT 120)

# The rig link's defences (issue 24, item 4): the real virtual_rig and hardware_bridge on real UDP
# sockets, the test as the other end and as rogue senders (domains 180..189, UDP ports 47100..47199).
rdip_add_test(rig_link_test SOURCES rig_link_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::cyclone rdip::rig_protocol rdip::control TIMEOUT 120 LABELS rt
  RESOURCE_LOCK busy_processes)
target_compile_definitions(rig_link_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>")
add_dependencies(rig_link_test virtual_rig hardware_bridge)

# DDS-Security on the real-time plane (issue 24, docs/security.md): the real virtual_rig,
# hardware_bridge, controller and scenario_runner joined as identities of a folder the test makes,
# against rt_intruder (unauthenticated, forged, or the read-only observer). Domains 190..193, UDP
# ports 47200..47231.
add_executable(rt_intruder rt_intruder.cpp)
target_link_libraries(rt_intruder PRIVATE rdip::cyclone CLI11::CLI11)
rdip_add_test(rt_security_test SOURCES rt_security_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::cyclone rdip::security TIMEOUT 120 LABELS rt RESOURCE_LOCK busy_processes)
target_compile_definitions(rt_security_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>"
  RDIP_CONTROLLER="$<TARGET_FILE:controller>" RDIP_RUNNER="$<TARGET_FILE:scenario_runner>"
  RDIP_INTRUDER="$<TARGET_FILE:rt_intruder>" RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(rt_security_test virtual_rig hardware_bridge controller scenario_runner rt_intruder rdip)

# The bridge's loop never waits on a DDS write (docs/realtime.md, "Writes never block the loop"):
# a stalled (SIGSTOPped) secured subscriber and secured late joiners against the real bridge.
# Domains 195..196, UDP ports 7210..7221.
add_executable(rt_stalled_reader rt_stalled_reader.cpp)
target_link_libraries(rt_stalled_reader PRIVATE rdip::cyclone CLI11::CLI11)
rdip_add_test(rt_write_stall_test SOURCES rt_write_stall_test.cpp
  LIBS rdip::test_util rdip_rt_test_util rdip::cyclone rdip::security TIMEOUT 120 LABELS rt RESOURCE_LOCK busy_processes)
target_compile_definitions(rt_write_stall_test PRIVATE
  RDIP_VIRTUAL_RIG="$<TARGET_FILE:virtual_rig>" RDIP_BRIDGE="$<TARGET_FILE:hardware_bridge>"
  RDIP_STALLED_READER="$<TARGET_FILE:rt_stalled_reader>")
add_dependencies(rt_write_stall_test virtual_rig hardware_bridge rt_stalled_reader)

# DDS-Security on the training plane (issue 24 item 2, docs/security.md): `rdip train --workers
# --security`, the services and `rdip monitor` joined as identities of folders the test makes
# (`rdip security init`), against plane_intruder (unauthenticated, forged, or a role without the
# permission). Domains 170..174.
add_executable(plane_intruder plane_intruder.cpp)
target_link_libraries(plane_intruder PRIVATE rdip::bus rdip::bus_plane rdip::idl_train_fastdds CLI11::CLI11)
rdip_add_test(plane_security_test SOURCES plane_security_test.cpp
  LIBS rdip::test_util rdip_rt_test_util TIMEOUT 300 LABELS dds RESOURCE_LOCK busy_processes)
target_compile_definitions(plane_security_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
  RDIP_BUFFER="$<TARGET_FILE:replay_buffer>" RDIP_LEARNER="$<TARGET_FILE:learner>"
  RDIP_WORKER="$<TARGET_FILE:sim_worker>" RDIP_PLANE_INTRUDER="$<TARGET_FILE:plane_intruder>")
add_dependencies(plane_security_test rdip replay_buffer learner sim_worker plane_intruder)

# Identification that knows when it cannot fit (issue 26): a plant with its lengths off Table 2.
rdip_add_test(sysid_misfit_test SOURCES sysid_misfit_test.cpp
              LIBS rdip::sysid rdip_virtual_rig_sim rdip::test_util TIMEOUT 300)
target_compile_definitions(sysid_misfit_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(sysid_misfit_test rdip)

# Quiet holds (issue 26): the catch at EP1 and EP3 through the virtual rig's plant and encoders,
# the bridge's observer and the controller's 100 Hz, in one process (no DDS, no clock).
rdip_add_test(hold_quiet_test SOURCES hold_quiet_test.cpp
  LIBS rdip::policy_controller rdip::estimation rdip_virtual_rig_sim)
