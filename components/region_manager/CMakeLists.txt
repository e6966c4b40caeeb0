# components/region_manager: the exploration's regions (paper, "Region Definition").
ralc_add_core_library(ralc_region_manager_core
  SOURCES core/region.cc
  DEPS ralc_common_core)

if(RALC_BUILD_TESTS)
  ralc_add_test(region_manager_core_test
    SOURCES test/region_test.cc
    DEPS ralc_region_manager_core)
endif()
