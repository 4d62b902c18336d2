include(GNUInstallDirs) # before INSTALL_INTERFACE uses CMAKE_INSTALL_INCLUDEDIR
# Sources by part, as the headers are; scene_files/ is the separate library below.
file(GLOB AGGLO_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/agglomerative/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dissimilarity/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/optimize/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lightcuts/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/runtime/*.cpp)
if(AGGLO_WITH_FLANN)
  list(APPEND AGGLO_ENGINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/spatial/flann_kmeans_tree.cpp)
  set(AGGLO_HAS_FLANN 1)
else()
  set(AGGLO_HAS_FLANN 0)
endif()
# agglo/config.hpp: the version and the optional parts, for the engine and its users alike.
configure_file(config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/agglo/config.hpp @ONLY)
add_library(agglo_engine STATIC ${AGGLO_ENGINE_SOURCES})
add_library(agglo::engine ALIAS agglo_engine)
set_target_properties(agglo_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME agglo POSITION_INDEPENDENT_CODE ON)
target_include_directories(agglo_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(agglo_engine PUBLIC cxx_std_20)
# DESIGN.md, "Floating-point rules": no FMA contraction, so d and its lower bounds round the same
# way in every translation unit, the consumer's included (the policies are header code).
target_compile_options(agglo_engine PUBLIC -ffp-contract=off)
target_link_libraries(agglo_engine PUBLIC TBB::tbb glm::glm PRIVATE $<BUILD_INTERFACE:agglo_warnings>)
# FLANN's k-means tree (spatial/flann_kmeans_tree.hpp) is header code compiled into one source
# file: its include directory privately (its headers are not ours to keep warning-free), and
# liblz4, which the index's virtual save and load functions reference (never called); users of
# the library need nothing of FLANN but that system library (a plain name in the export).
if(AGGLO_WITH_FLANN)
  find_package(flann REQUIRED)
  get_target_property(AGGLO_FLANN_INCLUDES flann::flann_cpp INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(agglo_engine SYSTEM PRIVATE ${AGGLO_FLANN_INCLUDES})
  target_link_libraries(agglo_engine PRIVATE lz4)
endif()
# Under the sanitizers the point-dimension dispatch (every builder at each of 16 dimensions) is
# compiled without optimisation: clang's ASan build of build_ward.cpp takes about 70 s at -O0
# against 235 s at -O1, and the tests give it small point sets only. Same code, same checks.
if(AGGLO_SANITIZE)
  set_source_files_properties(src/runtime/build_ward.cpp src/runtime/build_centroid.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS agglo_engine EXPORT aggloTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The scene-file library's headers (include/agglo/scene_files/, its sources src/scene_files/)
# only with that library.
set(agglo_header_excludes)
if(NOT AGGLO_WITH_SCENE_FILES)
  set(agglo_header_excludes PATTERN scene_files EXCLUDE)
endif()
install(DIRECTORY include/agglo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${agglo_header_excludes})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/agglo/config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/agglo)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/agglo)
install(EXPORT aggloTargets NAMESPACE agglo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
configure_package_config_file(aggloConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/aggloConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aggloConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aggloConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aggloConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)

if(NOT AGGLO_WITH_SCENE_FILES)
  return()
endif()

# agglo::scene_files: scene files (assimp meshes, Quake III levels through libzip) and the
# SCENE spec of the apps. A library of its own, so that agglo::engine's users need neither
# assimp nor libzip; installed as the package component `scene_files`, in its own export set
# (aggloSceneFilesTargets.cmake) that aggloConfig.cmake loads only when asked for.
# libzip through pkg-config: Debian 12's libzip-config.cmake fails unless the zipcmp,
# zipmerge and ziptool programs (not in libzip-dev) are installed. GLOBAL: the tests link it too.
find_package(assimp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(AGGLO_LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
file(GLOB AGGLO_SCENE_FILES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/scene_files/*.cpp)
add_library(agglo_scene_files STATIC ${AGGLO_SCENE_FILES_SOURCES})
add_library(agglo::scene_files ALIAS agglo_scene_files)
set_target_properties(agglo_scene_files PROPERTIES EXPORT_NAME scene_files OUTPUT_NAME agglo_scene_files
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(agglo_scene_files PUBLIC agglo_engine
  PRIVATE assimp::assimp PkgConfig::AGGLO_LIBZIP $<BUILD_INTERFACE:agglo_warnings>)
install(TARGETS agglo_scene_files EXPORT aggloSceneFilesTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT aggloSceneFilesTargets NAMESPACE agglo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agglo)
