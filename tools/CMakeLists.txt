# Every sub-folder with a CMakeLists.txt is one module (a library, a process or a test group).
file(GLOB _tp_subdirs LIST_DIRECTORIES true CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _tp_subdirs)
foreach(_d ${_tp_subdirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()
