# The Python module `agglo` (agglo.linkage, a drop-in for scipy.cluster.hierarchy.linkage): a
# pybind11 extension `agglo._core` over the public headers of agglo::engine, and the package's
# __init__.py, laid out in build/apps/python/agglo so that PYTHONPATH=build/apps/python imports it.
# Debian's interpreter first: it is the one whose NumPy, SciPy and pytest .ci/setup installs
# (a pyenv or venv python earlier in PATH would build a module its tests cannot run).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation (its serial-compilation warning would break -Werror).
pybind11_add_module(agglo_python MODULE NO_EXTRAS agglo_module.cpp)
set_target_properties(agglo_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/agglo)
target_link_libraries(agglo_python PRIVATE agglo::engine agglo_warnings)
configure_file(agglo/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/agglo/__init__.py COPYONLY)
set(AGGLO_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where `cmake --install` puts the agglo package, relative to the prefix (add it to PYTHONPATH)")
install(TARGETS agglo_python LIBRARY DESTINATION ${AGGLO_PYTHON_INSTALL_DIR}/agglo COMPONENT python)
install(FILES agglo/__init__.py DESTINATION ${AGGLO_PYTHON_INSTALL_DIR}/agglo COMPONENT python)
set(AGGLO_PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(AGGLO_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
