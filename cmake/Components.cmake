# Components: the units of the dependency order that README.md ("Components") draws.
#
#   nanoservo_component(<name> [TARGET] PATHS <path>... [DEPENDS <component>...])
#
# A component owns the files under its PATHS (folders or single files, relative to the project
# root; a file belongs to the component with the longest matching path) and may include from the
# components it DEPENDS on and, through them, from everything below. With TARGET the component
# is the CMake target nanoservo_<name> and DEPENDS become its link libraries, so CMake's link
# graph and the declared order are one and the same (a host build must define every such target;
# a cross build defines the firmware-side ones and skips the rest). Without TARGET the component
# is a group of executables (tests, images, benchmarks) that link what they use.
#
# All components are declared in one table, cmake/ComponentOrder.cmake, after every target
# exists, so that the table reads as the order itself.
#
# The declarations are written to ${CMAKE_BINARY_DIR}/components.txt, one line a component
# ("name|path,path|dep,dep"), which the include-direction test (tests/layout) checks every
# #include of the tree against.
function(nanoservo_component name)
  cmake_parse_arguments(arg "TARGET" "" "PATHS;DEPENDS" ${ARGN})
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "nanoservo_component(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  get_property(declared GLOBAL PROPERTY NANOSERVO_COMPONENT_NAMES)
  if(name IN_LIST declared)
    message(FATAL_ERROR "nanoservo_component(${name}) is declared twice")
  endif()
  foreach(dependency IN LISTS arg_DEPENDS)
    if(NOT dependency IN_LIST declared)
      message(FATAL_ERROR "nanoservo_component(${name}): '${dependency}' is not declared before it "
                          "(declare components from the bottom of the order up)")
    endif()
  endforeach()
  if(arg_TARGET)
    set(target nanoservo_${name})
    if(NOT TARGET ${target})
      if(NOT CMAKE_CROSSCOMPILING)
        message(FATAL_ERROR "nanoservo_component(${name} TARGET): no target ${target}")
      endif()
      _nanoservo_record_component()
      return()
    endif()
    get_target_property(type ${target} TYPE)
    set(scope PUBLIC)
    if(type STREQUAL "INTERFACE_LIBRARY")
      set(scope INTERFACE)
    endif()
    foreach(dependency IN LISTS arg_DEPENDS)
      # A dependency without a target (a cross build's host-only component) has nothing to link.
      if(TARGET nanoservo_${dependency})
        target_link_libraries(${target} ${scope} nanoservo_${dependency})
      endif()
    endforeach()
  endif()
  _nanoservo_record_component()
endfunction()

macro(_nanoservo_record_component)
  list(JOIN arg_PATHS "," _paths)
  list(JOIN arg_DEPENDS "," _depends)
  set_property(GLOBAL APPEND PROPERTY NANOSERVO_COMPONENT_NAMES ${name})
  set_property(GLOBAL APPEND PROPERTY NANOSERVO_COMPONENT_LINES "${name}|${_paths}|${_depends}")
endmacro()

# Writes components.txt; called once, at the end of the top-level CMakeLists.txt.
function(nanoservo_write_components)
  get_property(lines GLOBAL PROPERTY NANOSERVO_COMPONENT_LINES)
  list(JOIN lines "\n" text)
  file(WRITE ${CMAKE_BINARY_DIR}/components.txt "${text}\n")
endfunction()
