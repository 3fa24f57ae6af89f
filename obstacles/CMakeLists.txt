# Prediction fitting and the independent safety checker (pure: no DDS, no clock, no printing).
# The motion models they fit are in sim/ (mader_sim/models.hpp), scenario files in scenario/.
add_library(mader_obstacle_models
  src/fit.cpp
  src/verify.cpp
)
add_library(mader::obstacle_models ALIAS mader_obstacle_models)
target_include_directories(mader_obstacle_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mader_obstacle_models PUBLIC mader_core mader_sim)

# The obstacle process.
add_executable(mader-obstacles node/obstacles_main.cpp)
target_include_directories(mader-obstacles PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mader-obstacles PRIVATE mader_scenario mader_obstacle_models mader_sim mader_dds mader_cli ${OCTOMAP_LIBRARIES})
