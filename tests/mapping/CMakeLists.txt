# Unit tests of cairn_mapping: one GoogleTest executable per *_test.cc (see tests/CMakeLists.txt).
cairn_add_test_folder(cairn_mapping)
