# Installs the build tree into a scratch prefix and builds the examples against it, as a third
# party would: proves the exported package (targets, headers, dependencies, edgestamp_PLUGIN)
# is complete and relocatable, not just that the build tree works.
#
#   cmake -DBUILD_DIR=<edgestamp build> -DSOURCE_DIR=<edgestamp source> -DWORK_DIR=<scratch>
#         -P build_examples.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "build_examples.cmake: -D${var}=... is required")
  endif()
endforeach()

# A previous run's prefix or example cache would hide files the install no longer provides.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

# The examples link the installed static libraries, so they must be compiled by the same
# compiler, and configured with the same generator, as the project itself.
set(forwarded)
foreach(entry CMAKE_GENERATOR CMAKE_CXX_COMPILER CMAKE_BUILD_TYPE)
  file(STRINGS ${BUILD_DIR}/CMakeCache.txt line REGEX "^${entry}:[A-Z]+=")
  string(REGEX REPLACE "^[^=]*=" "" value "${line}")
  if(NOT value STREQUAL "")
    list(APPEND forwarded "-D${entry}=${value}")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "${what} failed (${rc}):\n  ${command}\n${out}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

function(build_example name)
  set(build ${WORK_DIR}/${name}-build)
  run_step("configure examples/${name}" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/${name}
           -B ${build} ${forwarded} -DCMAKE_PREFIX_PATH=${prefix})
  run_step("build examples/${name}" ${CMAKE_COMMAND} --build ${build})
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

build_example(embed)
# Once with the plugin named on the command line, once with the compiled-in edgestamp_PLUGIN,
# which checks the path the package computes relative to its own location.
run_step("run embed_example (argv plugin)"
         ${WORK_DIR}/embed-build/embed_example ${prefix}/lib/libedgestamp_estimators.so)
message("${step_output}")
run_step("run embed_example (edgestamp_PLUGIN)" ${WORK_DIR}/embed-build/embed_example)

# The installed CLI must find its plugin at ../lib without help from the environment.
unset(ENV{EDGESTAMP_PLUGIN})
run_step("run installed edgestamp plugins" ${prefix}/bin/edgestamp plugins)

# The DDS controller example needs edgestamp::idl; it talks to a card node, so it is only
# built here, not run.
if(EXISTS ${SOURCE_DIR}/examples/controller/CMakeLists.txt)
  build_example(controller)
endif()
