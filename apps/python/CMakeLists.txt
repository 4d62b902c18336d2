# The Python module `agglo` (agglo.linkage, a drop-in for scipy.cluster.hierarchy.linkage): a
# pybind11 extension `agglo._core` over the public headers of agglo::engine, and the package's
# Python files, laid out in build/apps/python/agglo so that PYTHONPATH=build/apps/python
# imports it.
# The interpreter the module is built for: -DPython3_EXECUTABLE (what pip install passes, the one
# that runs pip), else the active virtual environment's, else Debian's /usr/bin/python3, whose
# NumPy, SciPy and pytest .ci/setup installs (a pyenv python earlier in PATH would get a module
# its tests cannot run), else whichever FindPython3 finds.
if(NOT DEFINED Python3_EXECUTABLE)
  if(DEFINED ENV{VIRTUAL_ENV} AND EXISTS "$ENV{VIRTUAL_ENV}/bin/python")
    set(Python3_EXECUTABLE "$ENV{VIRTUAL_ENV}/bin/python")
  elseif(EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
message(STATUS "agglo Python module: for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}); -DPython3_EXECUTABLE=... picks another")
# NO_EXTRAS: no link-time optimisation (its serial-compilation warning would break -Werror).
pybind11_add_module(agglo_python MODULE NO_EXTRAS agglo_module.cpp)
set_target_properties(agglo_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/agglo)
target_link_libraries(agglo_python PRIVATE agglo::engine agglo_warnings)
file(GLOB AGGLO_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/agglo/*.py)
foreach(file IN LISTS AGGLO_PYTHON_FILES)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${CMAKE_CURRENT_BINARY_DIR}/agglo/${name} COPYONLY)
endforeach()
set(AGGLO_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where `cmake --install` puts the agglo package, relative to the prefix (add it to PYTHONPATH)")
install(TARGETS agglo_python LIBRARY DESTINATION ${AGGLO_PYTHON_INSTALL_DIR}/agglo COMPONENT python)
install(FILES ${AGGLO_PYTHON_FILES} DESTINATION ${AGGLO_PYTHON_INSTALL_DIR}/agglo COMPONENT python)
set(AGGLO_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(AGGLO_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
