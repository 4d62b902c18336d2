# ctest `python.install`: installs the `python` component of the build tree BUILD into a fresh
# PREFIX and imports agglo from there with PYTHON, as README tells users to; fails unless the
# module imported is the installed one and clusters.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --component python --prefix ${PREFIX}
  RESULT_VARIABLE installed)
if(NOT installed EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed (${installed})")
endif()
set(check "import agglo, numpy; assert agglo.__file__.startswith('${PREFIX}/'), agglo.__file__; z = agglo.linkage(numpy.array([[0.0], [1.0], [5.0]]), 'average'); assert z.tolist() == [[0, 1, 1, 2], [2, 3, 4.5, 3]], z.tolist(); print('imported', agglo.__file__)")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PREFIX}/lib/python3/dist-packages ${PYTHON} -c "${check}"
  RESULT_VARIABLE imported)
if(NOT imported EQUAL 0)
  message(FATAL_ERROR "the installed agglo module did not import and cluster (${imported})")
endif()
