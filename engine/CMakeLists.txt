include(GNUInstallDirs) # before INSTALL_INTERFACE uses CMAKE_INSTALL_INCLUDEDIR
file(GLOB AGGLO_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agglo_engine STATIC ${AGGLO_ENGINE_SOURCES})
add_library(agglo::engine ALIAS agglo_engine)
set_target_properties(agglo_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME agglo POSITION_INDEPENDENT_CODE ON)
target_include_directories(agglo_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(agglo_engine PUBLIC cxx_std_20)
# Floating-point rule (CONTRIBUTING.md): no FMA contraction, so d and its lower bounds round the
# same way in every translation unit, the consumer's included (the policies are header code).
target_compile_options(agglo_engine PUBLIC -ffp-contract=off)
target_link_libraries(agglo_engine PUBLIC TBB::tbb glm::glm PRIVATE $<BUILD_INTERFACE:agglo_warnings>)

include(CMakePackageConfigHelpers)
install(TARGETS agglo_engine EXPORT aggloTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/agglo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT aggloTargets NAMESPACE agglo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
configure_package_config_file(aggloConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/aggloConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aggloConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aggloConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aggloConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
