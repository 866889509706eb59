# Shared build settings: warnings and sanitizers, applied per target (no global flags).
add_library(actseq_build_options INTERFACE)
target_compile_options(actseq_build_options INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter -Wno-missing-field-initializers)
if(ACTSEQ_SANITIZE)
  target_compile_options(actseq_build_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                        -fno-sanitize-recover=undefined)
  target_link_options(actseq_build_options INTERFACE -fsanitize=address,undefined)
endif()
if(ACTSEQ_FUZZ)  # coverage feedback for libFuzzer in every library the fuzzers link
  target_compile_options(actseq_build_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# actseq_module(NAME SOURCES... DEPS ...) : one library per module, alias actseq::NAME.
function(actseq_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(actseq_${name} ${ARG_SOURCES})
    target_include_directories(actseq_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(actseq_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} actseq_build_options)
  else()
    add_library(actseq_${name} INTERFACE)
    target_include_directories(actseq_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(actseq_${name} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
  add_library(actseq::${name} ALIAS actseq_${name})
endfunction()

# actseq_test(NAME SOURCES... DEPS ...) : one gtest executable, its tests discovered for ctest.
function(actseq_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} actseq_test_support GTest::gtest_main GTest::gmock actseq_build_options)
  set(labels ${ARG_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()
