# The core (pure, and no solver behind it): fixed-size types, exact piecewise cubics (the wire
# form), polynomial sign changes, quantiles, double-integrator time bounds. The planner, the DDS
# layer, the obstacles and the monitor build on it; only the planner pulls in NLopt and GLPK.
add_library(mader_core
  src/kinematics.cpp
  src/parse.cpp
  src/piecewise.cpp
  src/polynomial.cpp
  src/samples.cpp
  src/statistics.cpp
  src/types.cpp
)
add_library(mader::core ALIAS mader_core)
set_target_properties(mader_core PROPERTIES EXPORT_NAME core)
target_include_directories(mader_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mader_core PUBLIC Eigen3::Eigen)
install(TARGETS mader_core EXPORT mader_ddsTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Strict JSON reading (mader/strict_json.hpp): the one reader of the run log and of the
# planning dumps. Apart from mader_core, which does not depend on nlohmann_json.
add_library(mader_strict_json src/strict_json.cpp)
add_library(mader::strict_json ALIAS mader_strict_json)
target_link_libraries(mader_strict_json PUBLIC mader_core nlohmann_json::nlohmann_json)
