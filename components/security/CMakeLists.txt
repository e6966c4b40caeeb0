# components/security: DDS Security credentials and documents (`ralc security init`, docs/security.md).
ralc_add_core_library(ralc_security_core
  SOURCES core/security.cc
  DEPS ralc_common_core tinyxml2::tinyxml2)

if(RALC_BUILD_TESTS)
  ralc_add_test(security_core_test
    SOURCES test/security_test.cc
    DEPS ralc_security_core ralc_test_support)
endif()
