# The installable package (cmake --install build --prefix PREFIX): the libraries, their public
# headers (include/pzt/...; each library's src/ headers are internal and stay behind), the
# program, and lib/cmake/pzt/pztConfig.cmake with its version file, so that an outside project
# says find_package(pzt 0.1) and links pzt::core, pzt::io, pzt::models, pzt::identify, pzt::tune,
# pzt::thesis, pzt::exporter or pzt::sweep. tests/package builds such a project against an installed tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(pzt_package_libraries pzt_core pzt_io pzt_models pzt_identify pzt_tune pzt_thesis pzt_export
                          pzt_sweep)
set_target_properties(pzt_core PROPERTIES EXPORT_NAME core)
set_target_properties(pzt_io PROPERTIES EXPORT_NAME io)
set_target_properties(pzt_models PROPERTIES EXPORT_NAME models)
set_target_properties(pzt_thesis PROPERTIES EXPORT_NAME thesis)
set_target_properties(pzt_identify PROPERTIES EXPORT_NAME identify)
set_target_properties(pzt_tune PROPERTIES EXPORT_NAME tune)
set_target_properties(pzt_export PROPERTIES EXPORT_NAME exporter)
set_target_properties(pzt_sweep PROPERTIES EXPORT_NAME sweep)

install(TARGETS ${pzt_package_libraries} EXPORT pztTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS pzt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core io models identify tune thesis export sweep)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

set(pzt_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/pzt)
install(EXPORT pztTargets NAMESPACE pzt:: DESTINATION ${pzt_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pztConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pztConfig.cmake INSTALL_DESTINATION ${pzt_cmake_dir}
  PATH_VARS CMAKE_INSTALL_BINDIR)
# 0.x: a minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pztConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pztConfig.cmake ${PROJECT_BINARY_DIR}/pztConfigVersion.cmake
  DESTINATION ${pzt_cmake_dir})
