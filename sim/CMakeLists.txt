# The simulated world below the DDS layer (pure: no DDS, no threads): the simulation clock, the
# fault shim's core (delays, loss, duplication, reordering, partitions), the id-list grammar and
# the obstacles' motion models. The DDS layer, the obstacles, the scenarios, the command lines
# and the agent's runtime build on it.
add_library(mader_sim
  src/fault_shim.cpp
  src/id_list.cpp
  src/models.cpp
)
add_library(mader::sim ALIAS mader_sim)
set_target_properties(mader_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(mader_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mader_sim PUBLIC mader_core)
install(TARGETS mader_sim EXPORT mader_ddsTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
