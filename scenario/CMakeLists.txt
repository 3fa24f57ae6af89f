# Scenario files (YAML, read once at the edge): the agents, the obstacles (their motion models
# come from sim/) and the run settings; one table-driven schema reads, validates and
# writes them. Pure: no DDS, no clock, no printing.
add_library(mader_scenario
  src/generate.cpp
  src/scenario.cpp
  src/static_map.cpp
)
add_library(mader::scenario ALIAS mader_scenario)
target_include_directories(mader_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mader_scenario PUBLIC mader_core mader_sim ${OCTOMAP_LIBRARIES} PRIVATE yaml-cpp mader_cli)

# Validates a scenario file and prints what the launch scripts need.
add_executable(mader-scenario node/scenario_main.cpp)
target_link_libraries(mader-scenario PRIVATE mader_scenario mader_cli)
