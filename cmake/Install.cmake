# `cmake --install BUILD --prefix P` lays out stepmap as a package others build on (docs/API.md):
#   P/bin/stepmap, P/bin/stepmap_bench           the programs (SPIR-V embedded: no build tree needed)
#   P/lib/libstepmap_*.a                         static libraries, position-independent
#   P/include/stepmap/<folder>/<file>.h          the public headers of scripts/public_headers.txt
#   P/include/stepmap/version.h
#   P/lib/cmake/stepmap/                         stepmapConfig.cmake, its version file, targets
# Consumers write find_package(stepmap 0.1 REQUIRED) and link stepmap::mapping, stepmap::planner,
# ... or the umbrella stepmap::stepmap; the config finds the libraries' own dependencies.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(STEPMAP_EXPORTED_LIBRARIES base core runtime kernels reference mapping loop planner localize
                               calib sim)
add_library(stepmap_all INTERFACE)
foreach(lib IN LISTS STEPMAP_EXPORTED_LIBRARIES)
  set_target_properties(stepmap_${lib} PROPERTIES EXPORT_NAME ${lib})
  add_library(stepmap::${lib} ALIAS stepmap_${lib})
  target_link_libraries(stepmap_all INTERFACE stepmap_${lib})
endforeach()
set_target_properties(stepmap_all PROPERTIES EXPORT_NAME stepmap)
add_library(stepmap::stepmap ALIAS stepmap_all)

list(TRANSFORM STEPMAP_EXPORTED_LIBRARIES PREPEND stepmap_ OUTPUT_VARIABLE exported_targets)
install(TARGETS ${exported_targets} stepmap_all EXPORT stepmapTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        # "stepmap/..." resolves from P/include, as it does from the build's include root.
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS stepmap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET stepmap_bench)
  install(TARGETS stepmap_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

file(STRINGS ${PROJECT_SOURCE_DIR}/scripts/public_headers.txt header_lines REGEX "^[^#]")
foreach(line IN LISTS header_lines)
  string(STRIP "${line}" pattern)
  file(GLOB headers RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/${pattern})
  if(NOT headers)
    message(FATAL_ERROR "scripts/public_headers.txt: ${pattern} matches no header")
  endif()
  foreach(header IN LISTS headers)
    get_filename_component(folder ${header} DIRECTORY)
    install(FILES ${PROJECT_SOURCE_DIR}/${header}
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stepmap/${folder})
  endforeach()
endforeach()
install(FILES ${STEPMAP_INCLUDE_ROOT}/stepmap/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stepmap)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/stepmap)
install(EXPORT stepmapTargets NAMESPACE stepmap:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stepmapConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/stepmapConfig.cmake
                              INSTALL_DESTINATION ${config_dir})
# 0.x: a minor version may change the public API (docs/API.md, "Versions").
write_basic_package_version_file(${PROJECT_BINARY_DIR}/stepmapConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/stepmapConfig.cmake
              ${PROJECT_BINARY_DIR}/stepmapConfigVersion.cmake DESTINATION ${config_dir})

# `cpack -G DEB` (in the build folder) packs this install as a Debian package for /usr. Its
# run-time dependencies come from the programs' and the Python module's shared libraries
# (dpkg-shlibdeps); building on the headers needs the libraries' -dev packages too, which it
# recommends.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stepmap)
set(CPACK_PACKAGE_VENDOR "stepmap")
set(CPACK_PACKAGE_CONTACT "stepmap developers <stepmap@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Online floor mapping on Vulkan and footstep planning for biped robots")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "mesa-vulkan-drivers | vulkan-icd")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "libeigen3-dev, libopencv-dev, libyaml-cpp-dev, libvulkan-dev, nlohmann-json3-dev, libembree-dev, python3-numpy")
include(CPack)
