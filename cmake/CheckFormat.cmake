# Run as `cmake -DSOURCE_DIR=... -DCLANG_FORMAT=... -P CheckFormat.cmake`: fails, naming the files,
# when any C++ file of the project differs from what clang-format makes of it (.clang-format).
file(GLOB_RECURSE files RELATIVE "${SOURCE_DIR}"
  "${SOURCE_DIR}/perception/*.h" "${SOURCE_DIR}/perception/*.cpp"
  "${SOURCE_DIR}/sim/*.h" "${SOURCE_DIR}/sim/*.cpp"
  "${SOURCE_DIR}/grasp/*.h" "${SOURCE_DIR}/grasp/*.cpp"
  "${SOURCE_DIR}/tools/*.h" "${SOURCE_DIR}/tools/*.cpp" "${SOURCE_DIR}/tools/*.inc"
  "${SOURCE_DIR}/tests/*.h" "${SOURCE_DIR}/tests/*.cpp")
# One clang-format process for every file (a process per file cost most of the check's time);
# it names each file that differs in its diagnostics ("FILE:LINE:COL: error: ...").
execute_process(COMMAND "${CLANG_FORMAT}" --dry-run --Werror ${files}
  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE result OUTPUT_QUIET ERROR_VARIABLE diagnostics)
set(unformatted "")
if(NOT result EQUAL 0)
  string(REGEX MATCHALL "[^\n]+:[0-9]+:[0-9]+: error:" violations "${diagnostics}")
  foreach(violation IN LISTS violations)
    string(REGEX REPLACE ":[0-9]+:[0-9]+: error:$" "" file "${violation}")
    list(APPEND unformatted "${file}")
  endforeach()
  list(REMOVE_DUPLICATES unformatted)
  if(NOT unformatted)
    message(FATAL_ERROR "clang-format failed (exit ${result}):\n${diagnostics}")
  endif()
endif()
list(LENGTH files checked)
if(unformatted)
  list(JOIN unformatted "\n  " listing)
  message(FATAL_ERROR "not formatted as .clang-format says (run clang-format -i on them):\n  ${listing}")
endif()
message(STATUS "${checked} files formatted as .clang-format says")
