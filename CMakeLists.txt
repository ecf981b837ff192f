cmake_minimum_required(VERSION 3.20)
project(animkit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests, benchmarks and the CLI are built by default only when animkit is the top-level project
# (not when another project add_subdirectory()s or FetchContent()s it).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(ANIMKIT_TOP_LEVEL ON)
else()
  set(ANIMKIT_TOP_LEVEL OFF)
endif()
option(ANIMKIT_WITH_RENDER "The render module: headless OpenGL on OSMesa, PNG, GIF/MP4 through ffmpeg" ON)
option(ANIMKIT_WITH_MOCAP "The mocap module: marker-based reconstruction on Ceres" ON)
if(ANIMKIT_WITH_RENDER AND ANIMKIT_WITH_MOCAP)
  set(animkit_cli_default ${ANIMKIT_TOP_LEVEL})
else()
  set(animkit_cli_default OFF)
endif()
option(ANIMKIT_BUILD_CLI "Build the animkit command-line tool (needs render and mocap)" ${animkit_cli_default})
option(ANIMKIT_BUILD_TESTS "Build the unit tests (needs the CLI)" ${animkit_cli_default})
option(ANIMKIT_BUILD_BENCH "Build the benchmarks" ${animkit_cli_default})
option(ANIMKIT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(ANIMKIT_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(ANIMKIT_PCH "Precompiled headers for the heavy dependencies (Eigen, GoogleTest, nlohmann-json)" ON)
option(ANIMKIT_PYTHON "The Python module animkit (pybind11 from Debian, against /usr/bin/python3)" OFF)
option(ANIMKIT_WERROR "Treat warnings in animkit's own code as errors (CI)" OFF)
if(ANIMKIT_BUILD_CLI AND NOT (ANIMKIT_WITH_RENDER AND ANIMKIT_WITH_MOCAP))
  message(FATAL_ERROR "ANIMKIT_BUILD_CLI needs ANIMKIT_WITH_RENDER and ANIMKIT_WITH_MOCAP")
endif()
if(ANIMKIT_PYTHON AND NOT (ANIMKIT_WITH_RENDER AND ANIMKIT_WITH_MOCAP))
  message(FATAL_ERROR "ANIMKIT_PYTHON needs ANIMKIT_WITH_RENDER and ANIMKIT_WITH_MOCAP")
endif()
if((ANIMKIT_BUILD_TESTS OR ANIMKIT_FUZZ) AND NOT ANIMKIT_BUILD_CLI)
  message(FATAL_ERROR "ANIMKIT_BUILD_TESTS and ANIMKIT_FUZZ need ANIMKIT_BUILD_CLI")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# GCC 12's -Wmaybe-uninitialized fires inside Eigen's fixed-size expressions once inlined into
# our code (false positives on fixed-size vectors that are fully written): reported, not an error.
set(ANIMKIT_WARNINGS -Wall -Wextra -Wno-unused-parameter $<$<BOOL:${ANIMKIT_WERROR}>:-Werror>
    $<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)

if(ANIMKIT_SANITIZE OR ANIMKIT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ANIMKIT_FUZZ)
  # Coverage instrumentation for libFuzzer in every library; the fuzz targets link the driver.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

# The one version: the project's, written into animkit/core/version.h (animkit --version, the
# glTF generator string) and into the package's config-version and pkg-config files.
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/animkit/core/version.h @ONLY)

# One library per module, target animkit_<name>, exported as animkit::<name>. Public headers
# live in include/animkit/<name>/, private ones and the sources in src/animkit/<name>/.
# DEPS lists animkit modules and the dependencies public headers include (PUBLIC); PRIVATE the
# rest. Header-only private dependencies are build-time only, so the installed package does not
# ask for them.
set(ANIMKIT_MODULES "")
function(animkit_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/animkit/${name}/*.cpp)
  add_library(animkit_${name} ${srcs})
  add_library(animkit::${name} ALIAS animkit_${name})
  target_include_directories(animkit_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(animkit_${name} PUBLIC Eigen3::Eigen ${M_DEPS})
  foreach(dep IN LISTS M_PRIVATE)
    target_link_libraries(animkit_${name} PRIVATE $<BUILD_INTERFACE:${dep}>)
  endforeach()
  target_compile_options(animkit_${name} PRIVATE ${ANIMKIT_WARNINGS})
  set_target_properties(animkit_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  # Eigen is in nearly every translation unit: parse it once per module.
  if(ANIMKIT_PCH)
    target_precompile_headers(animkit_${name} PRIVATE <Eigen/Core> <Eigen/Geometry> <string> <vector>)
  endif()
  set(ANIMKIT_MODULES ${ANIMKIT_MODULES} ${name} PARENT_SCOPE)
endfunction()

# The core: Eigen, nlohmann-json and tinygltf (+ stb_image) alone.
animkit_module(core)
animkit_module(curves DEPS animkit_core)
animkit_module(skeleton DEPS animkit_core)
animkit_module(clips DEPS animkit_core animkit_curves)
animkit_module(deform DEPS animkit_core)
animkit_module(scene DEPS animkit_clips animkit_core animkit_curves animkit_deform animkit_skeleton)
animkit_module(ik DEPS animkit_core animkit_skeleton)
animkit_module(io DEPS animkit_core animkit_deform animkit_ik animkit_scene animkit_skeleton
               PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(animkit_io PRIVATE ${TINYGLTF_INCLUDE_DIR} ${STB_INCLUDE_DIR})
# Run-time blending: layers, masks, additive clips, crossfades, root motion (ozz's job style).
animkit_module(blend DEPS animkit_clips animkit_core animkit_scene animkit_skeleton)
# sqrt without errno (nothing reads it) lets the normalisation of rotations run as vectors;
# the SoA kernels pass 64-byte vectors between inline helpers (no ABI crosses the module).
target_compile_options(animkit_blend PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -Wno-psabi>)
# Procedural motion: spring bones (VRMC_springBone) stepped after the animation, and baked.
animkit_module(procedural DEPS animkit_clips animkit_core animkit_scene animkit_skeleton)
# Retargeting: bone maps (presets, JSON, a guess by names and topology) and the transfer.
animkit_module(retarget DEPS animkit_clips animkit_core animkit_ik animkit_scene animkit_skeleton
               PRIVATE nlohmann_json::nlohmann_json)
set(ANIMKIT_REQUIRES_PRIVATE "")
set(ANIMKIT_LIBS_PRIVATE "")
# Motion capture: reuses the ik solvers per frame; the io readers give the markers.
if(ANIMKIT_WITH_MOCAP)
  find_package(Ceres 2 REQUIRED)
  animkit_module(mocap DEPS animkit_clips animkit_core animkit_ik animkit_io animkit_scene animkit_skeleton
                 PRIVATE nlohmann_json::nlohmann_json)
  # Ceres is a compiled library: a static animkit_mocap needs it at link time, also when installed.
  target_link_libraries(animkit_mocap PRIVATE Ceres::ceres)
endif()
# Headless rendering on Mesa's OSMesa (software GL; Debian libosmesa6-dev), PNG via stb.
if(ANIMKIT_WITH_RENDER)
  find_library(OSMESA_LIBRARY OSMesa REQUIRED)
  find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
  find_path(STB_IMAGE_WRITE_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
  animkit_module(render DEPS animkit_clips animkit_core animkit_curves animkit_deform animkit_scene)
  target_include_directories(animkit_render PRIVATE ${OSMESA_INCLUDE_DIR} ${STB_INCLUDE_DIR} ${STB_IMAGE_WRITE_INCLUDE_DIR})
  # libOSMesa is opened on first render (render/gl_loader.cpp), not linked: processes that never
  # render do not load it and the LLVM it brings. The library is still required to build (its
  # headers) and at run time to render.
  target_link_libraries(animkit_render PRIVATE ${CMAKE_DL_LIBS})
endif()

# animkit::animkit: every module built.
add_library(animkit INTERFACE)
add_library(animkit::animkit ALIAS animkit)
foreach(m IN LISTS ANIMKIT_MODULES)
  target_link_libraries(animkit INTERFACE animkit_${m})
endforeach()

if(ANIMKIT_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB cli_srcs CONFIGURE_DEPENDS src/cli/*.cpp)
  add_executable(animkit_cli ${cli_srcs})
  set_target_properties(animkit_cli PROPERTIES OUTPUT_NAME animkit)
  target_include_directories(animkit_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(animkit_cli PRIVATE animkit CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_options(animkit_cli PRIVATE ${ANIMKIT_WARNINGS})
  install(TARGETS animkit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The package: find_package(animkit [COMPONENTS mocap render]) or pkg-config animkit.
set(ANIMKIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/animkit)
set(installed_targets animkit)
foreach(m IN LISTS ANIMKIT_MODULES)
  list(APPEND installed_targets animkit_${m})
endforeach()
install(TARGETS ${installed_targets} EXPORT animkitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(m IN LISTS ANIMKIT_MODULES)
  install(DIRECTORY include/animkit/${m} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/animkit)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/include/animkit/core/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/animkit/core)
install(EXPORT animkitTargets NAMESPACE animkit:: DESTINATION ${ANIMKIT_CMAKE_DIR})
# Compiled dependencies that a static module links (none appear in public headers).
set(ANIMKIT_CONFIG_DEPENDENCIES "")
if(ANIMKIT_WITH_MOCAP)
  set(ANIMKIT_CONFIG_DEPENDENCIES "# The static mocap library links Ceres.\nfind_dependency(Ceres 2)\n")
endif()
configure_package_config_file(cmake/animkitConfig.cmake.in ${PROJECT_BINARY_DIR}/animkitConfig.cmake
                              INSTALL_DESTINATION ${ANIMKIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/animkitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/animkitConfig.cmake ${PROJECT_BINARY_DIR}/animkitConfigVersion.cmake
        DESTINATION ${ANIMKIT_CMAKE_DIR})
# pkg-config: the modules in dependency order (static libraries: dependents first).
set(ANIMKIT_PC_LIBS "")
foreach(m render mocap retarget blend procedural io ik scene clips deform skeleton curves core)
  if(m IN_LIST ANIMKIT_MODULES)
    string(APPEND ANIMKIT_PC_LIBS " -lanimkit_${m}")
  endif()
endforeach()
if(ANIMKIT_WITH_MOCAP)
  set(ANIMKIT_PC_LIBS_PRIVATE "-lceres -lglog")
endif()
if(ANIMKIT_WITH_RENDER)
  string(APPEND ANIMKIT_PC_LIBS_PRIVATE " -ldl")  # OSMesa itself is opened at run time
endif()
# The .pc file finds its prefix from where it lies (relocatable, as the CMake package is).
file(RELATIVE_PATH ANIMKIT_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(cmake/animkit.pc.in ${PROJECT_BINARY_DIR}/animkit.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/animkit.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(ANIMKIT_PYTHON)
  add_subdirectory(python)
endif()
if(ANIMKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANIMKIT_BUILD_BENCH AND NOT ANIMKIT_SANITIZE AND NOT ANIMKIT_FUZZ)
  add_subdirectory(bench)
endif()
if(ANIMKIT_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
