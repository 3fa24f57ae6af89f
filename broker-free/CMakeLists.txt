# The DDS layer: wire types generated from idl/, RAII wrappers, QoS, conversion between wire and
# core types (src/wire.cpp) and validation. It needs the core types only, not the planner.
idlc_generate(TARGET mader_msgs FILES ${PROJECT_SOURCE_DIR}/idl/mader_msgs.idl)
# idlc_generate makes an interface target that hands its generated C source to every consumer;
# the source is compiled once, here, instead, and its header installed with the others.
get_target_property(MADER_MSGS_SOURCES mader_msgs INTERFACE_SOURCES)

add_library(mader_dds src/dds.cpp src/wire.cpp ${MADER_MSGS_SOURCES})
add_library(mader::dds ALIAS mader_dds)
set_target_properties(mader_dds PROPERTIES EXPORT_NAME dds)
target_include_directories(mader_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mader_dds PUBLIC CycloneDDS::ddsc mader_core)
# Cyclone's DDS Security plugins (docs/security.md): Debian installs them beside the library in a
# folder the dynamic linker does not search, so secure participants name them by full path.
find_path(MADER_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
                /usr/local/lib /usr/lib
          NO_DEFAULT_PATH)
if(NOT MADER_DDS_SECURITY_PLUGIN_DIR)
  message(WARNING "Cyclone DDS security plugins (libdds_security_auth.so) not found: --security will not work")
  set(MADER_DDS_SECURITY_PLUGIN_DIR "")
endif()
target_compile_definitions(mader_dds PUBLIC MADER_DDS_SECURITY_PLUGIN_DIR="${MADER_DDS_SECURITY_PLUGIN_DIR}")
install(TARGETS mader_dds EXPORT mader_ddsTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mader_msgs.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Publishes malformed and hostile trajectory messages (fault experiments).
add_executable(mader-hostile node/hostile_main.cpp)
target_link_libraries(mader-hostile PRIVATE mader_dds mader_sim mader_cli nlohmann_json::nlohmann_json)

# OS-level faults in network namespaces: holds or drops the packets an NFQUEUE rule hands it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NFQ REQUIRED IMPORTED_TARGET libnetfilter_queue)
add_executable(mader-netq node/netq_main.cpp)
target_link_libraries(mader-netq PRIVATE mader_sim mader_cli PkgConfig::NFQ)

# The round trip of a trajectory-sized message, plain or secure (docs/security.md, "Cost").
add_executable(mader-rtt node/rtt_main.cpp)
target_link_libraries(mader-rtt PRIVATE mader_dds mader_sim mader_cli nlohmann_json::nlohmann_json)
