# Obstacle motion models, prediction fitting and the independent safety checker (pure: no DDS,
# no clock, no printing).
add_library(mader_obstacle_models
  src/models.cpp
  src/fit.cpp
  src/verify.cpp
)
add_library(mader::obstacle_models ALIAS mader_obstacle_models)
target_include_directories(mader_obstacle_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mader_obstacle_models PUBLIC mader_planner)
