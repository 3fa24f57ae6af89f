# The planner library (pure: no DDS, no clock, no threads, no printing).
add_library(mader_planner
  src/auglag.cpp
  src/basis.cpp
  src/bspline.cpp
  src/cheap_separation.cpp
  src/commit_ack.cpp
  src/deconfliction.cpp
  src/enclosure.cpp
  src/escape.cpp
  src/guide.cpp
  src/hull.cpp
  src/max_margin.cpp
  src/octopus.cpp
  src/optimizer.cpp
  src/optimizer_alternating.cpp
  src/optimizer_joint.cpp
  src/optimizer_problem.cpp
  src/optimizer_step.cpp
  src/planner.cpp
  src/separator.cpp
  src/spline_maps.cpp
  src/standoff.cpp
)
add_library(mader::planner ALIAS mader_planner)
set_target_properties(mader_planner PROPERTIES EXPORT_NAME planner)
target_include_directories(mader_planner PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mader_planner PUBLIC mader_core PRIVATE NLopt::nlopt_cxx GLPK::glpk Qhull::qhull_r)
install(TARGETS mader_planner EXPORT mader_ddsTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Planning problems and failed iterations as JSON (the agent's dumps, the benchmark's replays).
add_library(mader_plan_json io/src/plan_json.cpp)
target_include_directories(mader_plan_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io/include)
target_link_libraries(mader_plan_json PUBLIC mader_planner nlohmann_json::nlohmann_json)
target_link_libraries(mader_plan_json PRIVATE mader_strict_json)

# The agent's parts (configuration, inbox, outbox, recovery, commit controller, threads): no
# DDS in them (they do not link mader_dds); the transport and the clock are injected
# (agent/runtime/include/mader_agent), and they speak in core types (mader/samples.hpp).
find_package(Threads REQUIRED)
add_library(mader_agent_runtime
  runtime/src/agent_config.cpp
  runtime/src/agent_node.cpp
  runtime/src/commit_controller.cpp
  runtime/src/delay_check.cpp
  runtime/src/failure_dumps.cpp
  runtime/src/inbox.cpp
  runtime/src/map_boxes.cpp
  runtime/src/outbox.cpp
  runtime/src/recovery.cpp
  runtime/src/vehicle_memory.cpp
)
add_library(mader::agent_runtime ALIAS mader_agent_runtime)
target_include_directories(mader_agent_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime/include
                           ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mader_agent_runtime PUBLIC mader_planner mader_sim Threads::Threads
                      PRIVATE ${OCTOMAP_LIBRARIES} yaml-cpp mader_cli mader_plan_json
                              nlohmann_json::nlohmann_json)

# The agent process: the DDS transport and main().
add_executable(mader-agent node/agent_main.cpp node/dds_transport.cpp)
target_include_directories(mader-agent PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/node)
target_link_libraries(mader-agent PRIVATE mader_agent_runtime mader_planner mader_sim mader_dds mader_cli)
add_executable(mader-goal node/goal_main.cpp)
target_link_libraries(mader-goal PRIVATE mader_dds mader_cli)

# What the agents of a scenario get of its static map (box counts, overhang, free width).
add_executable(mader-map-audit node/map_audit_main.cpp)
target_link_libraries(mader-map-audit PRIVATE mader_agent_runtime mader_core mader_scenario mader_cli ${OCTOMAP_LIBRARIES})
