# Command lines of the project's programs: CLI11 with strict parsers for numbers, x,y,z vectors
# and id lists (the whole text must be the value: "3abc" is an error that names the flag), and
# one convention for --help (exit 0) and bad flags (exit 2). The settings tables (schema.hpp)
# give the scenario files' schema and the agent's flags and configuration keys.
add_library(mader_cli src/cli.cpp src/schema.cpp src/stop.cpp)
add_library(mader::cli ALIAS mader_cli)
target_include_directories(mader_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mader_cli PUBLIC CLI11::CLI11 mader_core yaml-cpp PRIVATE mader_sim)
