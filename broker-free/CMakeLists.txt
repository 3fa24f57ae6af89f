# The DDS layer: wire types generated from idl/, RAII wrappers, QoS, conversion and validation.
idlc_generate(TARGET mader_msgs FILES ${PROJECT_SOURCE_DIR}/idl/mader_msgs.idl)

add_library(mader_dds src/dds.cpp src/fault_shim.cpp src/wire.cpp)
add_library(mader::dds ALIAS mader_dds)
target_include_directories(mader_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mader_dds PUBLIC mader_msgs CycloneDDS::ddsc mader_planner)

# Publishes malformed and hostile trajectory messages (fault experiments).
add_executable(mader-hostile node/hostile_main.cpp)
target_link_libraries(mader-hostile PRIVATE mader_dds mader_cli nlohmann_json::nlohmann_json)

# OS-level faults in network namespaces: holds or drops the packets an NFQUEUE rule hands it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NFQ REQUIRED IMPORTED_TARGET libnetfilter_queue)
add_executable(mader-netq node/netq_main.cpp)
target_link_libraries(mader-netq PRIVATE mader_dds mader_cli PkgConfig::NFQ)
