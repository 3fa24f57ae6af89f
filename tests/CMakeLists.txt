# What each test links: the libraries whose headers it includes (theirs come with them).
set(MADER_TEST_LINKS
  "agent_config_test:mader_agent_runtime mader_cli"
  "agent_node_test:mader_agent_runtime"
  "basis_test:mader_planner"
  "bench_reference_test:mader_bench_reference mader_plan_json"
  "bench_replay_test:mader_bench_problems mader_plan_json"
  "bspline_test:mader_planner"
  "cheap_separation_test:mader_planner"
  "cli_test:mader_cli"
  "commit_controller_test:mader_agent_runtime"
  "dds_test:mader_dds"
  "deconfliction_test:mader_agent_runtime"
  "delay_check_test:mader_agent_runtime"
  "enclosure_test:mader_planner"
  "escape_test:mader_agent_runtime"
  "failure_dumps_test:mader_agent_runtime mader_plan_json"
  "fault_shim_test:mader_sim"
  "fit_test:mader_obstacle_models"
  "guide_test:mader_planner"
  "hull_test:mader_planner"
  "inbox_test:mader_agent_runtime"
  "kinematics_test:mader_core"
  "map_boxes_test:mader_agent_runtime"
  "max_margin_test:mader_planner"
  "mcap_test:mader_monitor_core"
  "models_test:mader_sim"
  "monitor_metrics_test:mader_monitor_core mader_obstacle_models"
  "octopus_test:mader_planner"
  "optimizer_gradient_test:mader_planner"
  "optimizer_test:mader_planner"
  "outbox_test:mader_agent_runtime"
  "parse_test:mader_core"
  "piecewise_test:mader_core"
  "plan_json_test:mader_bench_problems mader_plan_json"
  "planner_test:mader_bench_problems"
  "polynomial_test:mader_core"
  "random_groups_test:mader_scenario"
  "recovery_test:mader_agent_runtime"
  "replay_test:mader_monitor_core"
  "run_log_test:mader_monitor_core mader_dds"
  "samples_test:mader_core"
  "scenario_test:mader_scenario"
  "scene_test:mader_monitor_core"
  "schema_test:mader_scenario mader_cli"
  "separator_test:mader_planner"
  "standoff_test:mader_planner mader_obstacle_models"
  "statistics_test:mader_core"
  "strict_json_test:mader_strict_json"
  "vehicle_memory_test:mader_agent_runtime"
  "verify_test:mader_obstacle_models"
  "wire_test:mader_dds mader_planner"
  "workspace_test:mader_core")

# One test executable per *_test.cpp file in this folder (one test file per source file).
file(GLOB MADER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${MADER_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(links "")
  foreach(row ${MADER_TEST_LINKS})
    if(row MATCHES "^${name}:(.*)$")
      string(REPLACE " " ";" links "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  if(NOT links)
    message(FATAL_ERROR "tests/${name}.cpp has no row in MADER_TEST_LINKS (tests/CMakeLists.txt)")
  endif()
  target_link_libraries(${name} PRIVATE ${links} GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endforeach()

# The layers (docs/layers.md): every include and link a room makes is one the table allows, and
# the checker fails on trees with forbidden includes, calls and links.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check.py
                               ${PROJECT_SOURCE_DIR})
add_test(NAME layering_check_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_test.py)
set_tests_properties(layering layering_check_test PROPERTIES TIMEOUT 60)

# dds_test makes credentials with `launcher/mader credentials`.
target_compile_definitions(dds_test PRIVATE MADER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The installed package: `cmake --install` into a scratch prefix, then tests/consumer (a project
# of its own) is configured, built and run against that prefix: find_package(mader_dds),
# mader::planner, mader::dds and mader::sim.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/install_consumer
                 -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/install_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)

# The integration tests and the sweep scripts pin their rate (--rate 1, what they ran at before
# swap.sh had a default rule), so their time and figures do not move with the machine.
# Integration through real DDS processes on loopback: a 4-agent swap with 2 dynamic obstacles
# must reach every goal with no collision (swap.sh exits 0 only then). Run alone: it is timed
# by the simulation clock, and the other tests would compete for the two cores.
add_test(NAME swap_integration
         COMMAND bash ${PROJECT_SOURCE_DIR}/launch-scripts/swap.sh
                 --scenario ${PROJECT_SOURCE_DIR}/launch-scripts/scenarios/circle4.yaml
                 --out ${CMAKE_BINARY_DIR}/swap_integration --timeout 60 --rate 1)
set_tests_properties(swap_integration PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)

# The fault path end to end (issue: robust mode under a 100 ms delay with zero collisions; a
# crash and restart with no jump; hostile input rejected while the run stays safe).
add_test(NAME fault_integration
         COMMAND bash ${PROJECT_SOURCE_DIR}/launch-scripts/swap.sh
                 --scenario ${PROJECT_SOURCE_DIR}/launch-scripts/scenarios/circle4.yaml
                 --mode robust --delay-ms 100
                 --out ${CMAKE_BINARY_DIR}/fault_integration --timeout 60 --rate 1)
add_test(NAME crash_restart_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fault_runs.sh crash
                 ${CMAKE_BINARY_DIR}/crash_restart_integration)
add_test(NAME hostile_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fault_runs.sh hostile
                 ${CMAKE_BINARY_DIR}/hostile_integration)
# Robust mode's acknowledged commit across a 4 s partition, with dynamic obstacles.
add_test(NAME partition_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fault_runs.sh partition
                 ${CMAKE_BINARY_DIR}/partition_integration)
set_tests_properties(fault_integration crash_restart_integration hostile_integration
                     partition_integration PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)

# DDS Security end to end (docs/security.md): a secure swap; an unauthenticated writer gets
# nothing taken; identities of another CA and plain participants are not matched; an
# authenticated writer that claims the agents' ids is refused as forged.
foreach(run swap plain auth forged)
  add_test(NAME secure_${run}_integration
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/secure_runs.sh ${run}
                   ${CMAKE_BINARY_DIR}/secure_${run}_integration)
  set_tests_properties(secure_${run}_integration PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endforeach()

# Safety under starvation (docs/safety.md): pillars and moving obstacles at rate 1 with a busy
# loop on every core beside the agents: no collision, no agent outside the workspace.
add_test(NAME hog_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/hog_run.sh ${CMAKE_BINARY_DIR}/hog_integration)
set_tests_properties(hog_integration PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# The OS-level path: 4 agents in network namespaces of their own, 100 ms delay and 10% loss on
# the packets between agents by iptables NFQUEUE + mader-netq, robust mode. Needs root: without
# it swap.sh exits 77 and ctest reports the test as skipped, not passed.
add_test(NAME netns_integration
         COMMAND bash ${PROJECT_SOURCE_DIR}/launch-scripts/swap.sh
                 --scenario ${PROJECT_SOURCE_DIR}/launch-scripts/scenarios/circle4.yaml
                 --netns --mode robust --delay-ms 100 --loss 0.1
                 --out ${CMAKE_BINARY_DIR}/netns_integration --timeout 60 --rate 1)
set_tests_properties(netns_integration PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# An interrupted run leaves nothing behind: SIGINT once the 4 agents run, then the launcher must
# exit 130 with none of its processes and (with --netns, as root; skipped otherwise) none of its
# network namespaces left.
add_test(NAME interrupt_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/interrupt_run.sh
                 ${CMAKE_BINARY_DIR}/interrupt_integration)
add_test(NAME interrupt_netns_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/interrupt_run.sh
                 ${CMAKE_BINARY_DIR}/interrupt_netns_integration --netns)
set_tests_properties(interrupt_integration interrupt_netns_integration PROPERTIES
                     TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The run log of a real run: a 3-agent swap (tests/integration/run_log_swap.yaml), whose
# run.jsonl run_log_check reads with readRunLog and checks against report.json
# (docs/run-log.md).
add_executable(run_log_check integration/run_log_check.cpp)
target_link_libraries(run_log_check PRIVATE mader_monitor_core mader_scenario)
add_test(NAME run_log_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_log_run.sh $<TARGET_FILE:run_log_check>)
set_tests_properties(run_log_integration PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# swap.sh's default rate for a few cores, agents and obstacles (--print-rate: nothing starts).
add_test(NAME rate_rule COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/rate_rule.sh)
set_tests_properties(rate_rule PROPERTIES TIMEOUT 60)

# Every program's command line: --help exits 0; unknown flags and bad numbers (3abc, 1e999,
# nan, empty) and x,y,z vectors exit 2 with a message that names the flag.
foreach(spec
    "mader-agent|--id|--start"
    "mader-goal|--id|--goal"
    "mader-hostile|--period"
    "mader-netq|--queue"
    "mader-rtt|--count"
    "mader-obstacles|--rate"
    "mader-scenario"
    "mader-monitor|--timeout"
    "mader-replay|--step"
    "mader-plots|--step"
    "mader-bench|--problems"
    "mader-map-audit|--reach")
  string(REPLACE "|" ";" args "${spec}")
  list(POP_FRONT args program)
  add_test(NAME flags_${program}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/bad_flags.sh
                   $<TARGET_FILE:${program}> ${args})
endforeach()

# mader-bench's --json output (through nlohmann): settings and cells, keys in their old order.
add_test(NAME bench_json
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/bench_json.sh
                 $<TARGET_FILE:mader-bench> ${CMAKE_BINARY_DIR}/bench_json.json)

# mader-bench --problems-from runs the binary itself.
target_compile_definitions(bench_replay_test PRIVATE MADER_BENCH="$<TARGET_FILE:mader-bench>")
add_dependencies(bench_replay_test mader-bench)

# The paper's worlds as the launch scripts read them: mader-scenario --check exits 0 on each.
file(GLOB MADER_PAPER_WORLDS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/launch-scripts/scenarios/paper_*.yaml)
foreach(world ${MADER_PAPER_WORLDS})
  get_filename_component(name ${world} NAME_WE)
  add_test(NAME check_${name} COMMAND $<TARGET_FILE:mader-scenario> --check ${world})
  set_tests_properties(check_${name} PROPERTIES TIMEOUT 60)
endforeach()

# mader-monitor refuses a kill and restart schedule that cannot be (exit 2, nothing written).
add_test(NAME monitor_schedule
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/monitor_schedule.sh
                 $<TARGET_FILE:mader-monitor> ${CMAKE_BINARY_DIR}/monitor_schedule)
set_tests_properties(monitor_schedule PROPERTIES TIMEOUT 60)

# swap.sh gives each run a DDS domain no other running run holds (a lock per domain).
add_test(NAME domain_lock
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/domain_lock.sh
                 ${PROJECT_SOURCE_DIR}/launch-scripts/swap.sh ${CMAKE_BINARY_DIR}/domain_lock)
set_tests_properties(domain_lock PROPERTIES TIMEOUT 60)

# The replay page in a real browser: a synthetic run log (tests/replay_fixture.hpp, no DDS),
# mader-replay, headless chromium on file:// (#t=5), and the screenshot decoded in Python: the
# agents' colours where their positions at t = 5 project in the top view, the time shown, no
# script error. Fails when chromium is missing (launch-scripts/deps.sh installs it).
add_executable(replay_fixture integration/replay_fixture_main.cpp)
target_include_directories(replay_fixture PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(replay_fixture PRIVATE mader_monitor_core)
add_test(NAME replay_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/replay_browser.sh
                 $<TARGET_FILE:replay_fixture> $<TARGET_FILE:mader-replay>
                 ${CMAKE_BINARY_DIR}/replay_browser)
set_tests_properties(replay_browser PROPERTIES TIMEOUT 180)
# The figures and run.mcap of a synthetic run (tests/integration/plots_fixture.cpp): mader-plots
# writes the series and run.mcap, launcher/mader_launch/draw.py the PNGs, @mcap/core (npm ci
# into the build folder, from tests/mcap) reads run.mcap back; the sweep figures from synthetic
# sweep folders. Fails, not skips, without node, npm or python3-matplotlib.
add_executable(plots_fixture integration/plots_fixture.cpp)
target_include_directories(plots_fixture PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(plots_fixture PRIVATE mader_monitor_core mader_scenario)
add_test(NAME plots_integration
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/plots_run.sh
                 $<TARGET_FILE:plots_fixture> $<TARGET_FILE:mader-plots>
                 ${CMAKE_BINARY_DIR}/plots_integration)
set_tests_properties(plots_integration PROPERTIES TIMEOUT 300)

# The committed converged reference and failure dumps are read from the source tree.
target_compile_definitions(bench_reference_test PRIVATE MADER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The launcher's unit tests (launcher/tests: the rate rule, the fault schedule, the fault spec,
# the argument errors, the domain lock, the processes' cleanup, the run's copy of a scenario with
# its seed (read back with this build's mader-scenario), sweep files, resume, aggregation), with
# the Python of the machine's Debian packages.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME launcher_unit
         COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${PROJECT_SOURCE_DIR}/launcher/tests
                 -t ${PROJECT_SOURCE_DIR}/launcher -v)
set_tests_properties(launcher_unit PROPERTIES ENVIRONMENT "MADER_BUILD_DIR=${CMAKE_BINARY_DIR}")

# No function outside the tests over 80 lines (universal-ctags; prints the longest either way).
add_test(NAME function_lengths
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/style/function_lengths.py
                 --root ${PROJECT_SOURCE_DIR})
