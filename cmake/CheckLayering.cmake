# Run as `cmake -DSOURCE_DIR=... -P CheckLayering.cmake`: fails, naming the file and the include,
# where a file includes a project header its room may not (the arrows of DEVELOPERS.md's table),
# or where a public header (any .h not named *_internal.h) includes a third-party library other
# than Eigen and the standard library's (STYLE habit 7: PCL, OpenCV, Bullet, EGL/GL and assimp
# stay in .cpp files and internal headers). The one exception: perception/core/json_file.h is the
# JSON helper, whose getters read nlohmann's type; only .cpp files and internal headers include it.
set(allowed_core "perception/core")
set(allowed_model "perception/core;perception/model")
set(allowed_frame "perception/core;perception/frame")
set(allowed_segmentation "perception/core;perception/frame;perception/segmentation")
set(allowed_classification
  "perception/core;perception/frame;perception/model;perception/segmentation;perception/classification")
set(allowed_registration "perception/core;perception/frame;perception/model;perception/registration")
set(allowed_transfer "perception/core;perception/frame;perception/model;perception/transfer")
set(allowed_pipeline "perception;perception/pipeline")
set(allowed_evaluation "perception")
set(allowed_sim
  "perception/core;perception/frame;perception/model;perception/segmentation;perception/classification;sim")
set(allowed_grasp "perception;sim;grasp")

set(violations "")
file(GLOB_RECURSE files RELATIVE "${SOURCE_DIR}"
  "${SOURCE_DIR}/perception/*.h" "${SOURCE_DIR}/perception/*.cpp"
  "${SOURCE_DIR}/sim/*.h" "${SOURCE_DIR}/sim/*.cpp"
  "${SOURCE_DIR}/grasp/*.h" "${SOURCE_DIR}/grasp/*.cpp")
foreach(file IN LISTS files)
  if(file MATCHES "^perception/([a-z_]+)/")
    set(room "${CMAKE_MATCH_1}")
  else()
    string(REGEX MATCH "^[a-z]+" room "${file}")
  endif()
  set(allowed "${allowed_${room}}")
  if(NOT allowed)
    list(APPEND violations "${file}: room '${room}' has no row in CheckLayering.cmake")
    continue()
  endif()
  file(STRINGS "${SOURCE_DIR}/${file}" includes REGEX "^#include [<\"]")
  foreach(line IN LISTS includes)
    if(line MATCHES "^#include \"((perception|sim|grasp|tools)/[^\"]*)\"")
      set(target "${CMAKE_MATCH_1}")
      set(ok FALSE)
      foreach(prefix IN LISTS allowed)
        string(LENGTH "${prefix}/" n)
        string(SUBSTRING "${target}" 0 ${n} head)
        if(head STREQUAL "${prefix}/")
          set(ok TRUE)
        endif()
      endforeach()
      if(NOT ok)
        list(APPEND violations "${file}: includes ${target}, which room '${room}' may not")
      endif()
      if(target STREQUAL "perception/core/json_file.h" AND file MATCHES "\\.h$"
         AND NOT file MATCHES "_internal\\.h$")
        list(APPEND violations "${file}: a public header includes the JSON helper (nlohmann types)")
      endif()
    elseif(file MATCHES "\\.h$" AND NOT file MATCHES "_internal\\.h$"
           AND NOT (file STREQUAL "perception/core/json_file.h" AND line MATCHES "<nlohmann/")
           AND line MATCHES "^#include <(pcl|opencv2|btBullet|Bullet|bullet|EGL|GL|assimp|nlohmann)")
      list(APPEND violations "${file}: a public header includes ${line}")
    endif()
  endforeach()
endforeach()
if(violations)
  list(JOIN violations "\n  " listing)
  message(FATAL_ERROR "layering broken:\n  ${listing}")
endif()
list(LENGTH files checked)
message(STATUS "${checked} files keep to the rooms' arrows")
