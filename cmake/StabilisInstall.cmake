# `cmake --install`: the library, its headers, the CLI and a CMake package, so that another
# project does find_package(Stabilis) and links Stabilis::runtime (header-only, no
# dependencies), Stabilis::runtime_json or Stabilis::core.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set_target_properties(stabilis PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS stabilis_core stabilis_runtime stabilis_runtime_json EXPORT StabilisTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS stabilis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Public headers only: internal/ and verify_internal/ folders are the library's private parts
# (they may include private dependencies such as yaml-cpp); tests/package compiles every
# installed header against the installed package alone.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/stabilis DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp"
        PATTERN "internal" EXCLUDE PATTERN "verify_internal" EXCLUDE)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Stabilis)
install(EXPORT StabilisTargets NAMESPACE Stabilis:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/StabilisConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/StabilisConfig.cmake INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/StabilisConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/StabilisConfig.cmake ${PROJECT_BINARY_DIR}/StabilisConfigVersion.cmake
        DESTINATION ${config_dir})
