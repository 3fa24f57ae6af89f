# The installed-package test: installs the build tree into a fresh prefix, then configures,
# builds and runs tests/consumer against that prefix only.
#   cmake -DBUILD_DIR=<build> -DWORK_DIR=<scratch> [-DCXX_LAUNCHER=ccache] -P install_test.cmake
foreach(v BUILD_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "${v} is required")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc})")
  endif()
endfunction()

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f mader_ddsConfig.cmake mader_ddsConfigVersion.cmake mader_ddsTargets.cmake planner.hpp
          types.hpp piecewise.hpp statistics.hpp samples.hpp wire.hpp fault_shim.hpp mader_msgs.h)
  file(GLOB_RECURSE found ${prefix}/*/${f})
  if(NOT found)
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
set(launcher)
if(CXX_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
run("configure" ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR} -B ${build} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix} ${launcher})
run("build" ${CMAKE_COMMAND} --build ${build})
run("run" ${build}/mader-consumer)
