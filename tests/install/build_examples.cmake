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

function(cached_value entry out)
  file(STRINGS ${BUILD_DIR}/CMakeCache.txt line REGEX "^${entry}:[A-Z]+=")
  string(REGEX REPLACE "^[^=]*=" "" value "${line}")
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# The layout the build was configured for (GNUInstallDirs, cmake/EdgestampLayout.cmake). A
# build for /usr (as a Debian package is; the sanitizer stage of scripts/test is) installs as
# a package does, with DESTDIR, into lib/<multiarch>; any other into a scratch prefix.
cached_value(CMAKE_INSTALL_PREFIX configured_prefix)
cached_value(CMAKE_INSTALL_LIBDIR libdir)
cached_value(CMAKE_INSTALL_BINDIR bindir)
cached_value(CMAKE_INSTALL_DATADIR datadir)
if(datadir STREQUAL "")  # GNUInstallDirs caches it empty: DATAROOTDIR then
  cached_value(CMAKE_INSTALL_DATAROOTDIR datadir)
endif()
if(configured_prefix STREQUAL "/usr")
  set(prefix ${WORK_DIR}/root/usr)
  set(install_command ${CMAKE_COMMAND} -E env DESTDIR=${WORK_DIR}/root
      ${CMAKE_COMMAND} --install ${BUILD_DIR})
else()
  set(prefix ${WORK_DIR}/prefix)
  set(install_command ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
endif()
set(plugindir ${prefix}/${libdir}/edgestamp)
set(installed_plugin ${plugindir}/libedgestamp_estimators.so)
message(STATUS "layout: prefix ${configured_prefix}, ${bindir}/, ${libdir}/edgestamp/, "
               "${datadir}/edgestamp/")

# The examples link the installed static libraries, so they must be compiled by the same
# compiler, and configured with the same generator, as the project itself.
set(forwarded)
foreach(entry CMAKE_GENERATOR CMAKE_CXX_COMPILER CMAKE_BUILD_TYPE)
  cached_value(${entry} value)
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

function(expect_in what text pattern)
  if(NOT text MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: expected to match '${pattern}' in:\n${text}")
  endif()
endfunction()

# build_example(NAME [cmake arguments...])
function(build_example name)
  set(build ${WORK_DIR}/${name}-build)
  run_step("configure examples/${name}" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/${name}
           -B ${build} ${forwarded} -DCMAKE_PREFIX_PATH=${prefix} ${ARGN})
  run_step("build examples/${name}" ${CMAKE_COMMAND} --build ${build})
endfunction()

run_step("install" ${install_command})

# Every part where the layout puts it: modules loaded by path in lib/<multiarch>/edgestamp,
# not in the linker's directory.
foreach(file ${bindir}/edgestamp ${libdir}/edgestamp/libedgestamp_estimators.so
             ${libdir}/edgestamp/libedgestamp_card_linux_counter.so ${libdir}/libedgestamp_core.a
             ${libdir}/cmake/edgestamp/edgestampConfig.cmake ${libdir}/pkgconfig/edgestamp.pc
             ${datadir}/edgestamp/plot_compare.py include/edgestamp/plugin_abi.h)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "the install has no ${file} under ${prefix}")
  endif()
endforeach()
file(GLOB stray ${prefix}/${libdir}/libedgestamp_estimators.so ${prefix}/${libdir}/libedgestamp_card_*.so)
if(stray)
  message(FATAL_ERROR "modules installed into the linker's directory: ${stray}")
endif()
message(STATUS "installed layout: ok")

# The estimators embedded without Fast DDS: the package is found and the example built with
# Fast DDS hidden from find_package (the dds component not asked for).
build_example(embed -DCMAKE_DISABLE_FIND_PACKAGE_fastrtps=ON -DCMAKE_DISABLE_FIND_PACKAGE_fastcdr=ON)
# Once with the plugin named on the command line, once with the compiled-in edgestamp_PLUGIN,
# which checks the path the package computes relative to its own location.
run_step("run embed_example (argv plugin)" ${WORK_DIR}/embed-build/embed_example ${installed_plugin})
message("${step_output}")
run_step("run embed_example (edgestamp_PLUGIN)" ${WORK_DIR}/embed-build/embed_example)

# find_package's contract: components, versions (SameMinorVersion while 0.x).
function(expect_find what expect_found)
  set(dir ${WORK_DIR}/find-${what})
  file(MAKE_DIRECTORY ${dir})
  file(WRITE ${dir}/CMakeLists.txt
       "cmake_minimum_required(VERSION 3.25)\nproject(find_${what} LANGUAGES CXX)\n"
       "find_package(edgestamp ${ARGN})\n"
       "message(STATUS \"found=\${edgestamp_FOUND} dds=\${edgestamp_dds_FOUND} \")\n"
       "file(GENERATE OUTPUT targets.txt CONTENT \"idl=$<TARGET_EXISTS:edgestamp::idl>\")\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${dir} -B ${dir}/build ${forwarded}
                          -DCMAKE_PREFIX_PATH=${prefix} ${FIND_EXTRA}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(expect_found AND NOT rc EQUAL 0)
    message(FATAL_ERROR "find_package(edgestamp ${ARGN}) failed:\n${out}")
  elseif(NOT expect_found AND rc EQUAL 0)
    message(FATAL_ERROR "find_package(edgestamp ${ARGN}) should not have found it:\n${out}")
  endif()
  set(find_output "${out}" PARENT_SCOPE)
  message(STATUS "find_package(edgestamp ${ARGN}): as expected")
endfunction()
set(FIND_EXTRA -DCMAKE_DISABLE_FIND_PACKAGE_fastrtps=ON -DCMAKE_DISABLE_FIND_PACKAGE_fastcdr=ON)
expect_find(plain TRUE 0.1 REQUIRED)
file(READ ${WORK_DIR}/find-plain/build/targets.txt targets)
expect_in("find_package(edgestamp) without dds" "${targets}" "^idl=0$")
expect_find(dds_without_fastdds FALSE 0.1 REQUIRED COMPONENTS dds)
expect_in("COMPONENTS dds without Fast DDS" "${find_output}" "fastrtps")
expect_find(optional_dds_without_fastdds TRUE 0.1 OPTIONAL_COMPONENTS dds)
expect_in("OPTIONAL_COMPONENTS dds without Fast DDS" "${find_output}" "found=(1|TRUE) dds= ")
set(FIND_EXTRA)
expect_find(dds TRUE 0.1 REQUIRED COMPONENTS dds)
file(READ ${WORK_DIR}/find-dds/build/targets.txt targets)
expect_in("find_package(edgestamp COMPONENTS dds)" "${targets}" "^idl=1$")
expect_find(unknown_component FALSE 0.1 REQUIRED COMPONENTS nonsense)
expect_in("an unknown component" "${find_output}" "no component 'nonsense'")
expect_find(next_minor FALSE 0.2 REQUIRED)
expect_in("0.2 against 0.1" "${find_output}" "compatible with requested version \"0.2\"")
expect_find(next_major FALSE 1.0 REQUIRED)
expect_in("1.0 against 0.1" "${find_output}" "compatible with requested version \"1.0\"")
expect_find(exact_patch TRUE 0.1.0 REQUIRED)

# The installed CLI must find its plugin in its own layout without help from the environment.
unset(ENV{EDGESTAMP_PLUGIN})
run_step("run installed edgestamp plugins" ${prefix}/${bindir}/edgestamp plugins)
expect_in("installed edgestamp plugins" "${step_output}" "^${installed_plugin}\n")
run_step("run installed edgestamp plugins linux_counter" ${prefix}/${bindir}/edgestamp plugins
         ${plugindir}/libedgestamp_card_linux_counter.so)
expect_in("installed edgestamp plugins linux_counter" "${step_output}" "card driver")

# The Python package, outside the source tree (so not finding <repo>/build), finds the plugin
# next to the installed edgestamp on PATH.
file(COPY ${SOURCE_DIR}/python/edgestamp DESTINATION ${WORK_DIR}/python)
file(WRITE ${WORK_DIR}/python/where.py
     "import edgestamp\nprint(edgestamp.default_plugin_path())\n")
run_step("python: edgestamp.default_plugin_path() with the installed edgestamp on PATH"
         ${CMAKE_COMMAND} -E env PATH=${prefix}/${bindir}:/usr/bin:/bin
         /usr/bin/python3 ${WORK_DIR}/python/where.py)
expect_in("python default_plugin_path()" "${step_output}" "^${installed_plugin}\n$")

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

run_step("run installed edgestamp plugins libmy_estimator.so" ${prefix}/${bindir}/edgestamp plugins
         ${my_plugin})
expect_in("edgestamp plugins" "${step_output}" "plugin  my_estimator 1\\.0\\.0")
expect_in("edgestamp plugins" "${step_output}" "moving_average: ")

run_step("run installed edgestamp compare examples/my_estimator/compare.yaml"
         ${CMAKE_COMMAND} -E chdir ${WORK_DIR} ${prefix}/${bindir}/edgestamp compare ${my}/compare.yaml
         --no-plots --out ${my}/out)
message("${step_output}")
# The report names each estimator's plugin: ours from the prefix, the user's from its build.
expect_in("compare" "${step_output}"
          "${installed_plugin} \\(edgestamp_estimators [^)]*\\): naive, ts")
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
set(ENV{PKG_CONFIG_PATH} ${prefix}/${libdir}/pkgconfig)
run_step("pkg-config --cflags edgestamp" ${pkg_config} --cflags edgestamp)
separate_arguments(pc_cflags UNIX_COMMAND "${step_output}")
file(STRINGS ${BUILD_DIR}/CMakeCache.txt cxx REGEX "^CMAKE_CXX_COMPILER:[A-Z]+=")
string(REGEX REPLACE "^[^=]*=" "" cxx "${cxx}")
separate_arguments(env_flags UNIX_COMMAND "$ENV{CXXFLAGS} $ENV{LDFLAGS}")
run_step("build examples/my_estimator with pkg-config" ${cxx} -std=c++17 -O2 -shared -fPIC
         -fvisibility=hidden ${pc_cflags} ${env_flags} -Wall -Wextra -Werror -Wl,--no-undefined
         ${SOURCE_DIR}/examples/my_estimator/my_estimator.cpp -o ${my}/libmy_estimator_pc.so)
run_step("run installed edgestamp plugins (pkg-config build)" ${prefix}/${bindir}/edgestamp plugins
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
run_step("installed edgestamp run with the example card driver" ${prefix}/${bindir}/edgestamp run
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
