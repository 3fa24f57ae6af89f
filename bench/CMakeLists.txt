# Problem generator shared by the benchmark and the planner property tests.
add_library(mader_bench_problems problems.cpp)
target_include_directories(mader_bench_problems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mader_bench_problems PUBLIC mader_planner mader_sim mader_obstacle_models)

add_library(mader_bench_reference reference.cpp)
target_include_directories(mader_bench_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mader_bench_reference PUBLIC nlohmann_json::nlohmann_json)

add_executable(mader-bench mader_bench.cpp)
target_link_libraries(mader-bench PRIVATE mader_bench_problems mader_bench_reference mader_planner mader_plan_json mader_cli nlohmann_json::nlohmann_json)
