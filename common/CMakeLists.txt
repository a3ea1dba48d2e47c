# One library per subfolder, each linked only with the dependencies docs/architecture.md allows.
foreach(sub util dem fit spec h5)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
