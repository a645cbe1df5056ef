# Python bindings (issue 13): the extension somac._somac (python/_somac.c,
# linked with libsomac.a) and the pure-Python package python/somac, laid out
# in ${CMAKE_BINARY_DIR}/python/somac so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import somac"
# works from the build tree.  Configured from the top-level CMakeLists.txt,
# which finds Python3 (Interpreter, Development.Module, NumPy).

set(SOMAC_PY_OUT ${CMAKE_BINARY_DIR}/python/somac)
set(SOMAC_PY_FILES __init__.py field.py plot.py)

Python3_add_library(somac_python MODULE WITH_SOABI _somac.c)
set_target_properties(somac_python PROPERTIES
  OUTPUT_NAME _somac
  LIBRARY_OUTPUT_DIRECTORY ${SOMAC_PY_OUT})
target_link_libraries(somac_python PRIVATE somac_static Python3::NumPy)

set(_somac_py_outputs)
foreach(f ${SOMAC_PY_FILES})
  add_custom_command(OUTPUT ${SOMAC_PY_OUT}/${f}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SOMAC_PY_OUT}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/somac/${f}
            ${SOMAC_PY_OUT}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/somac/${f}
    COMMENT "python/somac/${f}")
  list(APPEND _somac_py_outputs ${SOMAC_PY_OUT}/${f})
endforeach()
add_custom_target(somac_python_files ALL DEPENDS ${_somac_py_outputs})
add_dependencies(somac_python somac_python_files)

# Install beside the library.  The default is relative to the install prefix,
# in the layout the interpreter uses for its own prefix (Debian:
# lib/python3.X/dist-packages, which Debian's python3 searches under
# /usr/local; elsewhere lib/python3.X/site-packages); for another prefix add
# it to PYTHONPATH.  -DSOMAC_PYTHON_INSTALL_DIR=${Python3_SITEARCH} installs
# into the interpreter's own site directory instead.
if(Python3_SITEARCH MATCHES "dist-packages")
  set(_somac_site dist-packages)
else()
  set(_somac_site site-packages)
endif()
set(SOMAC_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_somac_site}"
    CACHE PATH "Where the somac Python package is installed (relative: under the prefix)")
install(TARGETS somac_python LIBRARY DESTINATION ${SOMAC_PYTHON_INSTALL_DIR}/somac)
list(TRANSFORM SOMAC_PY_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/somac/ OUTPUT_VARIABLE _somac_py_src)
install(FILES ${_somac_py_src} DESTINATION ${SOMAC_PYTHON_INSTALL_DIR}/somac)
