# The planner library (pure: no DDS, no clock, no threads, no printing).
add_library(mader_planner
  src/basis.cpp
  src/bspline.cpp
  src/commit_ack.cpp
  src/deconfliction.cpp
  src/enclosure.cpp
  src/hull.cpp
  src/octopus.cpp
  src/optimizer.cpp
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

# The agent process (thin layer: DDS, clock, threads).
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
add_library(mader_agent_node node/map_boxes.cpp)
target_include_directories(mader_agent_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/node ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mader_agent_node PUBLIC mader_planner ${OCTOMAP_LIBRARIES})
add_executable(mader-agent node/agent_main.cpp)
target_link_libraries(mader-agent PRIVATE mader_agent_node mader_dds yaml-cpp Threads::Threads)
add_executable(mader-goal node/goal_main.cpp)
target_link_libraries(mader-goal PRIVATE mader_dds)
