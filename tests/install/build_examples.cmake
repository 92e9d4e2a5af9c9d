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

# examples/my_estimator: a third-party estimator plugin, built by the package's
# edgestamp_add_estimator_plugin() (its post-build symbol check included), listed and ranked
# beside the built-in strategies by the installed CLI. Its compare.yaml is copied verbatim and
# run from another directory: `plugin: build/libmy_estimator.so` resolves against the config's
# folder, not the working directory.
set(my ${WORK_DIR}/my_estimator)
file(COPY ${SOURCE_DIR}/examples/my_estimator/compare.yaml DESTINATION ${my})
run_step("configure examples/my_estimator" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/my_estimator
         -B ${my}/build ${forwarded} -DCMAKE_PREFIX_PATH=${prefix})
run_step("build examples/my_estimator" ${CMAKE_COMMAND} --build ${my}/build)
set(my_plugin ${my}/build/libmy_estimator.so)

function(expect_in what text pattern)
  if(NOT text MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: expected to match '${pattern}' in:\n${text}")
  endif()
endfunction()

run_step("run installed edgestamp plugins libmy_estimator.so" ${prefix}/bin/edgestamp plugins
         ${my_plugin})
expect_in("edgestamp plugins" "${step_output}" "plugin  my_estimator 1\\.0\\.0")
expect_in("edgestamp plugins" "${step_output}" "moving_average: ")

run_step("run installed edgestamp compare examples/my_estimator/compare.yaml"
         ${CMAKE_COMMAND} -E chdir ${WORK_DIR} ${prefix}/bin/edgestamp compare ${my}/compare.yaml
         --no-plots --out ${my}/out)
message("${step_output}")
# The report names each estimator's plugin: ours from the prefix, the user's from its build.
expect_in("compare" "${step_output}"
          "${prefix}/lib/libedgestamp_estimators.so \\(edgestamp_estimators [^)]*\\): naive, ts")
expect_in("compare" "${step_output}" "${my_plugin} \\(my_estimator 1\\.0\\.0\\): ma8")
file(READ ${my}/out/parameters.csv parameters)
expect_in("parameters.csv" "${parameters}" "^scenario,estimator,key,value,plugin\n")
expect_in("parameters.csv" "${parameters}" "\nsine_pi_2,ma8,window,8,${my_plugin}\n")
# Both ranked overall, time stamping above the moving average (what the run gives: a window
# of 8 samples lags a 1 Hz sine by 3.5 ms, and a 5 Hz one more).
file(STRINGS ${my}/out/overall_ranking.csv overall)
set(rank_ts "")
set(rank_ma8 "")
foreach(row IN LISTS overall)
  if(row MATCHES "^([0-9]+),(ts|ma8),")
    set(rank_${CMAKE_MATCH_2} ${CMAKE_MATCH_1})
  endif()
endforeach()
if(rank_ts STREQUAL "" OR rank_ma8 STREQUAL "" OR NOT rank_ts LESS rank_ma8)
  message(FATAL_ERROR "overall_ranking.csv: expected ts ranked above ma8 (ts '${rank_ts}', "
                      "ma8 '${rank_ma8}'):\n${overall}")
endif()
message(STATUS "overall ranking: ts ${rank_ts}, ma8 ${rank_ma8}: ok")

# Without CMake: one compiler command with pkg-config's flags; the plugin needs only the
# headers. The installed CLI must load it like the CMake-built one.
find_program(pkg_config NAMES pkg-config pkgconf)
if(NOT pkg_config)
  message(FATAL_ERROR "pkg-config not found: the package's edgestamp.pc cannot be checked")
endif()
set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
run_step("pkg-config --cflags edgestamp" ${pkg_config} --cflags edgestamp)
separate_arguments(pc_cflags UNIX_COMMAND "${step_output}")
file(STRINGS ${BUILD_DIR}/CMakeCache.txt cxx REGEX "^CMAKE_CXX_COMPILER:[A-Z]+=")
string(REGEX REPLACE "^[^=]*=" "" cxx "${cxx}")
separate_arguments(env_flags UNIX_COMMAND "$ENV{CXXFLAGS} $ENV{LDFLAGS}")
run_step("build examples/my_estimator with pkg-config" ${cxx} -std=c++17 -O2 -shared -fPIC
         -fvisibility=hidden ${pc_cflags} ${env_flags} -Wall -Wextra -Werror -Wl,--no-undefined
         ${SOURCE_DIR}/examples/my_estimator/my_estimator.cpp -o ${my}/libmy_estimator_pc.so)
run_step("run installed edgestamp plugins (pkg-config build)" ${prefix}/bin/edgestamp plugins
         ${my}/libmy_estimator_pc.so)
expect_in("edgestamp plugins" "${step_output}" "moving_average: ")

# The installed header declares the entry point: a definition with another signature is a
# compile error in the plugin's build, not a crash in the host's.
file(WRITE ${my}/wrong_signature.cpp
     "#include <edgestamp/plugin_abi.h>\n"
     "EDGESTAMP_PLUGIN_EXPORT const void* edgestamp_plugin_v2(void) { return nullptr; }\n")
execute_process(COMMAND ${cxx} -std=c++17 -fsyntax-only ${pc_cflags} ${my}/wrong_signature.cpp
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "edgestamp_plugin_v2")
  message(FATAL_ERROR "an entry point with the wrong signature compiled (${rc}):\n${out}")
endif()
message(STATUS "an entry point with the wrong signature does not compile: ok")

# The card driver example, built against the installed package, feeds the installed card
# node and host: its estimates arrive at a subscriber (the run's monitor) and the host counts
# one valid estimate per batch and estimator. Intraprocess: no other test sees this domain.
build_example(card_driver)
set(driver ${WORK_DIR}/card_driver-build/libconstant_speed_card.so)
file(WRITE ${WORK_DIR}/card_driver.yaml
     "card:\n  type: driver\n  driver: ${driver}\n"
     "  parameters: {lines: 500, velocity_rad_s: 3.0, rate_hz: 1000}\n"
     "estimators:\n  - {name: naive, type: naive_difference}\n"
     "  - {name: ts, type: time_stamping, events: 5, order: 2}\n"
     "dds: {transport: intraprocess}\n")
run_step("installed edgestamp run with the example card driver" ${prefix}/bin/edgestamp run
         ${WORK_DIR}/card_driver.yaml --seconds 2 --monitor)
message("${step_output}")
if(NOT step_output MATCHES "host: ([0-9]+) batches, ([0-9]+) estimates, 0 invalid")
  message(FATAL_ERROR "edgestamp run: no host statistics line with 0 invalid batches")
endif()
set(batches ${CMAKE_MATCH_1})
set(estimates ${CMAKE_MATCH_2})
math(EXPR expected "2 * ${batches}")
if(batches LESS 500 OR NOT estimates EQUAL expected)
  message(FATAL_ERROR "edgestamp run: ${batches} batches, ${estimates} estimates "
                      "(expected >= 500 batches and 2 estimates each)")
endif()
expect_in("edgestamp run --monitor" "${step_output}" "ts")
message(STATUS "example card driver: ${batches} batches, ${estimates} estimates: ok")
