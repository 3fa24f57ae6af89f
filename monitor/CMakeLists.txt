# The monitor's core (pure: no DDS, no clock, no threads): metrics of a run computed from what
# was flown, and the JSON-lines run log.
# The replay page's template (monitor/replay/replay.html.in) is compiled in as a string:
# configure_file re-runs when the template changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html.in MADER_REPLAY_PAGE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/replay/replay_template.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/replay_template.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html.in)
add_library(mader_monitor_core
  src/flown.cpp
  src/mcap.cpp
  src/metrics.cpp
  src/replay.cpp
  src/run_log.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/replay_template.cpp
  src/scene.cpp
)
add_library(mader::monitor_core ALIAS mader_monitor_core)
target_include_directories(mader_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mader_monitor_core PUBLIC mader_core mader_scenario nlohmann_json::nlohmann_json
                      PRIVATE mader_strict_json)

# mader-replay OUT/: OUT/run.jsonl to the self-contained page OUT/replay.html (docs/replay.md).
add_executable(mader-replay node/replay_main.cpp)
target_link_libraries(mader-replay PRIVATE mader_monitor_core mader_cli)

# The monitor process: subscribes to everything, writes run.jsonl and report.json.
find_package(Threads REQUIRED)
add_executable(mader-monitor node/monitor_main.cpp)
target_link_libraries(mader-monitor PRIVATE mader_monitor_core mader_dds mader_sim mader_scenario
                      mader_cli Threads::Threads)

# Offline, from a run's folder or a sweep's: the series behind the plots (launcher/mader_launch/draw.py
# draws them) and the run's scene as run.mcap (docs/plots.md).
add_executable(mader-plots node/plots_main.cpp)
target_link_libraries(mader-plots PRIVATE mader_monitor_core mader_scenario mader_cli)
