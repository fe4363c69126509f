// The owner of the test suites' shared precompiled header (tests/CMakeLists.txt:
// hexapose_test_pch); the suites reuse its header, this object itself is linked by none.
