# tools/check_architecture on small fake trees: clean ones pass, each kind of violation fails.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME check_architecture_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture_test.py
                 ${HM_ROOT}/tools/check_architecture)
