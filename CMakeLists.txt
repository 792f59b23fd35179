cmake_minimum_required(VERSION 3.18)
project(graspd VERSION 0.8.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRASPD_BUILD_TESTS "Build the C++ tests (ctest)" ON)
option(GRASPD_BUILD_CLI "Build graspd_cli" ON)
option(GRASPD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPD_PYTHON "Building the Python wheel (installs the library next to the package)" OFF)
# `make test` compiles the library three times (the tests' build, the sanitizer build and the
# wheel); the wheel's objects are the tests' build's, flag for flag, so ccache serves them.
# On by default only where graspd is the top-level project (not under add_subdirectory); a
# launcher the user set is kept.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  option(GRASPD_CCACHE "Compile through ccache when it is installed" ON)
else()
  option(GRASPD_CCACHE "Compile through ccache when it is installed" OFF)
endif()
if(GRASPD_CCACHE)
  find_program(GRASPD_CCACHE_PROGRAM ccache)
  foreach(lang C CXX)
    if(GRASPD_CCACHE_PROGRAM AND NOT CMAKE_${lang}_COMPILER_LAUNCHER)
      set(CMAKE_${lang}_COMPILER_LAUNCHER "${GRASPD_CCACHE_PROGRAM}")
    endif()
  endforeach()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(assimp REQUIRED)
find_package(tinyxml2 QUIET CONFIG)
if(NOT TARGET tinyxml2::tinyxml2)
  find_path(TINYXML2_INCLUDE_DIR tinyxml2.h REQUIRED)
  find_library(TINYXML2_LIBRARY tinyxml2 REQUIRED)
  add_library(tinyxml2::tinyxml2 UNKNOWN IMPORTED)
  set_target_properties(tinyxml2::tinyxml2 PROPERTIES IMPORTED_LOCATION "${TINYXML2_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${TINYXML2_INCLUDE_DIR}")
endif()

if(GRASPD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(GRASPD_SOURCES
  cpp/src/common/crc32c.cpp
  cpp/src/common/parallel.cpp
  cpp/src/mesh/mesh.cpp
  cpp/src/mesh/mesh_query.cpp
  cpp/src/mesh/mass_properties.cpp
  cpp/src/mesh/sample_surface.cpp
  cpp/src/sdf/grid_build.cpp
  cpp/src/sdf/grid_io.cpp
  cpp/src/sdf/grid_sample_block.cpp
  cpp/src/sdf/fusion.cpp
  cpp/src/kinematics/urdf.cpp
  cpp/src/kinematics/hand_model.cpp
  cpp/src/kinematics/hand_tree.cpp
  cpp/src/kinematics/resolve_uri.cpp
  cpp/src/kinematics/link_geometry.cpp
  cpp/src/kinematics/contact_points.cpp
  cpp/src/kinematics/self_collision.cpp
  cpp/src/kinematics/fk.cpp
  cpp/src/kinematics/transform_points.cpp
  cpp/src/contact/hand_contact.cpp
  cpp/src/contact/grasp_metric.cpp
  cpp/src/contact/contact_block.cpp
  cpp/src/contact/wrench.cpp
  cpp/src/synth/energy.cpp
  cpp/src/synth/energy_terms.cpp
  cpp/src/synth/energy_relaxed.cpp
  cpp/src/synth/disturbances.cpp
  cpp/src/synth/terms.cpp
  cpp/src/synth/relaxed_kernel.cpp
  cpp/src/synth/hand_frame.cpp
  cpp/src/synth/approach.cpp
  cpp/src/synth/hand_infer.cpp
  cpp/src/synth/synthesize.cpp
  cpp/src/capi/capi_common.cpp
  cpp/src/capi/capi_sdf.cpp
  cpp/src/capi/capi_hand.cpp
  cpp/src/capi/capi_kinematics.cpp
  cpp/src/capi/capi_contact.cpp
  cpp/src/capi/capi_mesh.cpp
  cpp/src/capi/capi_dynamics.cpp
  cpp/src/capi/capi_synth.cpp
  cpp/src/capi/capi_fusion.cpp)

# The engine, compiled once: linked into the shared library and into the tests
# (which reach the C++ internals).
add_library(graspd_objects OBJECT ${GRASPD_SOURCES})
target_include_directories(graspd_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/src>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>)
target_link_libraries(graspd_objects PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX assimp::assimp tinyxml2::tinyxml2)
target_compile_definitions(graspd_objects PUBLIC GRASPD_BUILDING_LIBRARY)
set_target_properties(graspd_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(graspd_objects PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Kernels in four AVX2 lanes: their own units, compiled for AVX2 + FMA and called only
# after a run-time CPU check; the library itself stays generic x86-64.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(GRASPD_AVX2_SOURCES cpp/src/synth/relaxed_kernel_avx2.cpp cpp/src/contact/contact_block_avx2.cpp)
  target_sources(graspd_objects PRIVATE ${GRASPD_AVX2_SOURCES})
  set_source_files_properties(${GRASPD_AVX2_SOURCES} PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(cpp/src/synth/relaxed_kernel.cpp cpp/src/contact/contact_block.cpp
                              PROPERTIES COMPILE_DEFINITIONS GRASPD_HAVE_AVX2_KERNELS)
endif()

# The shared library: only the C ABI (GRASPD_API) is exported.
add_library(graspd SHARED $<TARGET_OBJECTS:graspd_objects>)
add_library(graspd::graspd ALIAS graspd)
target_include_directories(graspd PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(graspd PRIVATE OpenMP::OpenMP_CXX assimp::assimp tinyxml2::tinyxml2)
set_target_properties(graspd PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")  # std:: template instances would leak out otherwise
  target_link_options(graspd PRIVATE "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/graspd.map")
  set_property(TARGET graspd APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/graspd.map)
endif()
if(NOT GRASPD_PYTHON)  # a wheel cannot hold the soname symlinks
  set_target_properties(graspd PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()

include(GNUInstallDirs)
if(GRASPD_BUILD_CLI)
  # nlohmann-json writes the grasp files: the CLI needs it, the library does not.
  find_package(nlohmann_json 3.2 REQUIRED)
  add_executable(graspd_cli cpp/cli/graspd_cli.cpp cpp/cli/cli_common.cpp cpp/cli/cmd_hand.cpp cpp/cli/cmd_sdf.cpp
                 cpp/cli/cmd_synth.cpp cpp/cli/synth_args.cpp cpp/cli/synth_run.cpp cpp/cli/grasp_file.cpp
                 cpp/cli/python_command.cpp cpp/cli/synth_constraints.cpp)
  target_link_libraries(graspd_cli PRIVATE graspd nlohmann_json::nlohmann_json)
  target_compile_options(graspd_cli PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_compile_definitions(graspd_cli PRIVATE GRASPD_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The Python that runs `graspd_cli eval` / `fuse` (docs/cli.md): recorded next to the
  # installed binary as graspd_cli.python. The wheel build records its own interpreter.
  set(GRASPD_PYTHON_EXECUTABLE "" CACHE FILEPATH "Python (with graspd installed) for graspd_cli eval and fuse")
  set(_graspd_cli_python "${GRASPD_PYTHON_EXECUTABLE}")
  if(GRASPD_PYTHON AND NOT _graspd_cli_python AND Python_EXECUTABLE)
    set(_graspd_cli_python "${Python_EXECUTABLE}")
  endif()
  if(_graspd_cli_python)
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/graspd_cli.python "${_graspd_cli_python}\n")
  else()
    file(REMOVE ${CMAKE_CURRENT_BINARY_DIR}/graspd_cli.python)
  endif()
  if(GRASPD_PYTHON)
    set_target_properties(graspd_cli PROPERTIES INSTALL_RPATH "$ORIGIN")
  else()
    set_target_properties(graspd_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  endif()
endif()

if(GRASPD_PYTHON AND SKBUILD_STATE STREQUAL "editable")
  # Editable installs import the package from python/graspd: put the library there.
  add_custom_command(TARGET graspd POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:graspd> ${CMAKE_CURRENT_SOURCE_DIR}/python/graspd/)
endif()
if(GRASPD_PYTHON)
  # scikit-build-core: the library and CLI go inside the Python package.
  install(TARGETS graspd LIBRARY DESTINATION graspd RUNTIME DESTINATION graspd)
  if(GRASPD_BUILD_CLI)
    install(TARGETS graspd_cli RUNTIME DESTINATION graspd)
    if(_graspd_cli_python)
      install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspd_cli.python DESTINATION graspd)
    endif()
  endif()
else()
  install(TARGETS graspd EXPORT graspdTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY cpp/include/graspd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(GRASPD_BUILD_CLI)
    install(TARGETS graspd_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    if(_graspd_cli_python)
      install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspd_cli.python DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endif()
  include(CMakePackageConfigHelpers)
  install(EXPORT graspdTargets NAMESPACE graspd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspd)
  configure_package_config_file(cmake/graspdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/graspdConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspd)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspdConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/graspdConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/graspd)
endif()

if(GRASPD_BUILD_TESTS AND NOT GRASPD_PYTHON)
  enable_testing()
  foreach(t test_sdf test_mesh_query test_kinematics test_contact test_contact_block test_hand_contact test_grasp_metric test_capi test_synth test_fusion test_wrench test_object_dynamics
            test_hand_build test_sample_surface test_self_collision
            test_grid_io)
    add_executable(${t} tests_cpp/${t}.cpp)
    target_link_libraries(${t} PRIVATE graspd_objects)
    add_test(NAME ${t} COMMAND ${t} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
endif()

# The CLI's own tests: the grasp-file writer, and `eval` from a C++ install without Python.
if(GRASPD_BUILD_CLI AND GRASPD_BUILD_TESTS AND NOT GRASPD_PYTHON)
  add_executable(test_cli tests_cpp/test_cli.cpp cpp/cli/grasp_file.cpp cpp/cli/cli_common.cpp cpp/cli/synth_args.cpp
                          cpp/cli/synth_constraints.cpp)
  target_include_directories(test_cli PRIVATE cpp/cli)
  target_link_libraries(test_cli PRIVATE graspd nlohmann_json::nlohmann_json)
  add_test(NAME test_cli COMMAND test_cli WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT _graspd_cli_python)  # a C++ build that records no Python says what to do
    add_test(NAME cli_eval_without_python COMMAND env -i PATH=/usr/bin:/bin $<TARGET_FILE:graspd_cli> eval --help)
    set_tests_properties(cli_eval_without_python PROPERTIES
      PASS_REGULAR_EXPRESSION "is implemented in the graspd Python package.*python3 -m pip install ${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endif()
