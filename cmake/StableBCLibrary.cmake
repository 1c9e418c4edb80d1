# One layer of the toolkit as a static library with a namespaced alias and
# installable public headers:
#
#   stablebc_add_library(<component>
#     HEADER_DIRS <dir>...   source folders whose *.h are this layer's public headers
#     SOURCES <file>...)
#
# creates the target stablebc_<component> (alias and export name
# stablebc::<component>). A header in src/loss/ or models/ is included as
# <stablebc/loss/...> or <stablebc/models/...>, both in this tree and from an
# installed package: the build tree gets include/stablebc/<area> links to the
# source folders, the install tree gets copies of the headers.
include(GNUInstallDirs)

set(STABLEBC_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)

function(stablebc_add_library component)
  cmake_parse_arguments(ARG "" "" "HEADER_DIRS;SOURCES" ${ARGN})
  set(target stablebc_${component})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(stablebc::${component} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${component})
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${STABLEBC_BUILD_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  stablebc_project_target(${target})

  file(MAKE_DIRECTORY ${STABLEBC_BUILD_INCLUDE_DIR}/stablebc)
  foreach(dir IN LISTS ARG_HEADER_DIRS)
    get_filename_component(area ${dir} NAME)
    set(link ${STABLEBC_BUILD_INCLUDE_DIR}/stablebc/${area})
    if(NOT EXISTS ${link})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${link} SYMBOLIC)
    endif()
    file(GLOB headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.h)
    install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stablebc/${area})
  endforeach()

  install(TARGETS ${target} EXPORT StableBC_${component}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT StableBC_${component} NAMESPACE stablebc::
          FILE StableBC_${component}Targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/StableBC)
endfunction()
