# Every figure quoted in README.md and docs/*.md is rerun (issue 13): the tags in the docs, the
# registry docs/figures.tsv, and a test per run (suites DocsFigures*; --gtest_filter='*DocsFigures*').
target_sources(mrac_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/docs/figures_test.cpp
)
