// A shared library without featbench's entry points (tests/test_plugins.cpp).
extern "C" __attribute__((visibility("default"))) int some_other_library_function() { return 42; }
