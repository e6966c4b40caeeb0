# Cross-component, multi-process and configuration tests.
