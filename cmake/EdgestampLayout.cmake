# Where an install puts each part (GNUInstallDirs), and how the executable finds its plugin,
# card drivers and plot scripts from its own location: relative paths computed here, at
# configure time, so a /usr prefix (lib/<multiarch>) and a moved prefix both work.
#
#   bin/edgestamp                                  CMAKE_INSTALL_BINDIR
#   lib/<multiarch>/edgestamp/libedgestamp_*.so    the plugin and the bundled card drivers:
#                                                  modules loaded by path, not linked, so not
#                                                  in the linker's directory
#   lib/<multiarch>/libedgestamp_*.a, cmake/, pkgconfig/
#   include/edgestamp/                             CMAKE_INSTALL_INCLUDEDIR
#   share/edgestamp/plot_*.py                      CMAKE_INSTALL_DATADIR
#
# The build tree keeps its own layout (build/bin, build/lib: the user-facing names).
set(edgestamp_install_plugindir ${CMAKE_INSTALL_LIBDIR}/edgestamp)
set(edgestamp_install_datadir ${CMAKE_INSTALL_DATADIR}/edgestamp)
set(edgestamp_install_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/edgestamp)

foreach(dir BINDIR LIBDIR INCLUDEDIR DATADIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    message(FATAL_ERROR "edgestamp is relocatable: CMAKE_INSTALL_${dir} must be relative to "
                        "the prefix, not '${CMAKE_INSTALL_${dir}}'")
  endif()
endforeach()
# Relative to the executable's folder, e.g. ../lib/x86_64-linux-gnu/edgestamp for /usr.
file(RELATIVE_PATH edgestamp_bin_to_plugindir /prefix/${CMAKE_INSTALL_BINDIR}
     /prefix/${edgestamp_install_plugindir})
file(RELATIVE_PATH edgestamp_bin_to_datadir /prefix/${CMAKE_INSTALL_BINDIR}
     /prefix/${edgestamp_install_datadir})
