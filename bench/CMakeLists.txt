# Benchmarks: one folder per module, each with its own CMakeLists.txt.
foreach(suite dem cg fem compare)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
