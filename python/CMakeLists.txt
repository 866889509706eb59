# The Python module `actseq` (pybind11): maps, the labeler, datasets with their rasters and eval's metrics over the
# same libraries as the command line, without LibTorch. Built as <build>/python/actseq.<abi>.so with its type stubs
# beside it: PYTHONPATH=<build>/python makes `import actseq` find both.
# An extension is a shared object: the libraries it links are built position-independent (-fPIC), and since they are
# the CLI's libraries too, the actseq binaries then link PIC objects (not their default -fPIE): the machine code of
# every binary changes (globals and calls may go through the GOT/PLT, a little slower in tight loops). Results do not:
# PIC changes how code is addressed, not the arithmetic (no -march or -ffast-math here, so no new FMA contraction).
foreach(library core map data labeler eval predictor render pipeline)
  set_target_properties(actseq_${library} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
pybind11_add_module(actseq_python MODULE NO_EXTRAS
  src/module.cpp src/errors.cpp src/map_bindings.cpp src/label_bindings.cpp src/dataset_bindings.cpp
  src/metrics_bindings.cpp)
set_target_properties(actseq_python PROPERTIES OUTPUT_NAME actseq LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(actseq_python PRIVATE actseq::pipeline actseq::labeler actseq::predictor actseq::eval
                                            actseq::map actseq::data actseq::core nlohmann_json::nlohmann_json
                                            fmt::fmt actseq_build_options)
add_custom_command(TARGET actseq_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/actseq.pyi
                           ${CMAKE_CURRENT_BINARY_DIR}/actseq.pyi)

# cmake --install: the module and its stubs into a site folder of the interpreter it was built for. The default,
# lib/python<X.Y>/dist-packages, is on Debian's sys.path for the prefixes /usr/local and /usr; another prefix needs
# PYTHONPATH=<prefix>/<this folder>.
set(ACTSEQ_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix (or absolute)")
install(TARGETS actseq_python LIBRARY DESTINATION ${ACTSEQ_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES actseq.pyi DESTINATION ${ACTSEQ_PYTHON_INSTALL_DIR} COMPONENT python)
