# The Python module: build/python/nde5d/, a package of pure-Python wrappers
# (options as keyword arguments, Open3D interop) around the compiled
# _nde5d extension. docs/python.md.

# Debian's interpreter (its numpy, pytest, matplotlib and Open3D come from
# scripts/setup), unless one is named (pip passes its own).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)  # pybind11-dev

set(NDE5D_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the tests run")
set(NDE5D_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/nde5d CACHE INTERNAL "")
# NO_EXTRAS: no link-time optimization (the bindings are thin; it made each
# link 30 s, and clang-tidy cannot read g++'s LTO flags).
pybind11_add_module(nde5d_python MODULE NO_EXTRAS
  src/module.cpp src/errors.cpp src/geometry.cpp src/stages.cpp)
set_target_properties(nde5d_python PROPERTIES OUTPUT_NAME _nde5d
                      LIBRARY_OUTPUT_DIRECTORY ${NDE5D_PYTHON_DIR})
target_link_libraries(nde5d_python PRIVATE nde5d::nde5d nlohmann_json::nlohmann_json
                      nde5d_warnings)
target_compile_definitions(nde5d_python PRIVATE NDE5D_VERSION="${PROJECT_VERSION}")

# The package's Python files beside the extension, copied when they change.
set(NDE5D_PYTHON_FILES __init__.py __init__.pyi _options.py py.typed)
set(copied)
foreach(f ${NDE5D_PYTHON_FILES})
  add_custom_command(OUTPUT ${NDE5D_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/nde5d/${f} ${NDE5D_PYTHON_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nde5d/${f})
  list(APPEND copied ${NDE5D_PYTHON_DIR}/${f})
endforeach()
add_custom_target(nde5d_python_files ALL DEPENDS ${copied})
add_dependencies(nde5d_python nde5d_python_files)
