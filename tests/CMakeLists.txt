# One GoogleTest executable per layer folder; every test is discovered into ctest with the
# label of its suite: `unit` (exact behaviour, fast, also run under the sanitizers),
# `convergence` (learning quality, release build only) and `experiments` (--quick runs).
include(GoogleTest)

function(sert_test_suite folder label)
  cmake_parse_arguments(S "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  if(NOT srcs)
    return()
  endif()
  set(target sert_${folder}_tests)
  add_executable(${target} ${srcs})
  target_link_libraries(${target} PRIVATE ${S_DEPS} GTest::gtest GTest::gtest_main GTest::gmock sert_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # common/ helpers
  target_compile_options(${target} PRIVATE ${SERT_TEST_COMPILE_OPTIONS})
  sert_unity(${target})  # GoogleTest's and gmock's templates once per suite, not per file
  sert_precompile(${target} GROUP tests <gtest/gtest.h> <gmock/gmock.h>)
  target_compile_definitions(${target} PRIVATE
    SERT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SERT_MAPS_DIR="${PROJECT_SOURCE_DIR}/maps"
    SERT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # COST orders a parallel ctest on a fresh build (no CTestCostData.txt yet): the long
  # convergence trainings start first, not last with one core idle behind them.
  set(cost 1)
  if(label STREQUAL "convergence")
    set(cost 1000)
  elseif(label STREQUAL "experiments")
    set(cost 10)
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label} COST ${cost})
endfunction()

sert_test_suite(core unit DEPS sert_core)
sert_test_suite(world unit DEPS sert_world)
sert_test_suite(planners unit DEPS sert_planners)
sert_test_suite(nn unit DEPS sert_nn sert_planners sert_train)  # train: the lookahead's no-allocation test
sert_test_suite(replay unit DEPS sert_replay)
sert_test_suite(agents unit DEPS sert_agents)
sert_test_suite(fault unit DEPS sert_train)
sert_test_suite(train unit DEPS sert_train)
sert_test_suite(cli unit DEPS sert_train)
sert_test_suite(viz unit DEPS sert_viz sert_planners)
sert_test_suite(shards unit DEPS sert_experiments)  # merge and --reuse-training inputs
if(TARGET sert_cli_tests AND TARGET sert)
  add_dependencies(sert_cli_tests sert)  # the CLI tests run the built binary
endif()
sert_test_suite(convergence convergence DEPS sert_train)
sert_test_suite(experiments experiments DEPS sert_experiments)
if(TARGET sert_experiments_tests AND TARGET sert)
  add_dependencies(sert_experiments_tests sert)  # the --quick runs use the built binary
endif()

# The episode viewer in a real browser (Debian's chromium, headless): label `browser`, which
# `make test` runs with the rest; skipped (exit 77) only where chromium is not installed.
if(TARGET sert)
  find_program(SERT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT SERT_PYTHON3)
    find_program(SERT_PYTHON3 python3)
  endif()
  add_test(NAME Browser.ViewerShowsTheTraceAtEveryProbedStep
           COMMAND ${SERT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_browser_test.py
                   $<TARGET_FILE:sert> ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(Browser.ViewerShowsTheTraceAtEveryProbedStep
                       PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600 COST 30)
  # No page runs or shows as markup what its trace (or its edited data) carries.
  add_test(NAME Browser.NoPageRunsOrShowsMarkupFromItsData
           COMMAND ${SERT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_markup_browser_test.py
                   $<TARGET_FILE:sert> ${CMAKE_CURRENT_BINARY_DIR}/browser_markup)
  set_tests_properties(Browser.NoPageRunsOrShowsMarkupFromItsData
                       PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600 COST 20)
endif()

# The installed tree (cmake --install) runs on its own, away from the source tree.
if(TARGET sert)
  add_test(NAME Install.InstalledSertRunsAnExperimentFromAnyFolder
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_COMMAND}
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(Install.InstalledSertRunsAnExperimentFromAnyFolder
                       PROPERTIES LABELS experiments COST 20)
endif()

# The Slurm path (scripts/slurm-fig14.sh) on a one-node Slurm started by the test itself:
# registered where slurm-wlm and munge are installed (scripts/install-deps installs them).
find_program(SERT_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(SERT_MUNGED munged PATHS /usr/sbin)
if(TARGET sert AND SERT_SLURMCTLD AND SERT_MUNGED)
  add_test(NAME Slurm.Fig14ArrayMergesToTheUnshardedResult
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_fig14_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:sert>)
  set_tests_properties(Slurm.Fig14ArrayMergesToTheUnshardedResult
                       PROPERTIES LABELS slurm TIMEOUT 1500 COST 40)
endif()
