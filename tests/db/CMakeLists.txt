# hitch::db: real SQLite files in temporary folders. Suites are named Store* (ctest -R Store).
# The schema and durability tests also reach db/src (the migration runner) and SQLite itself.
foreach(name test_store_schema test_store_rows test_store_trajectories test_store_writer
             test_store_durability)
  hitch_add_test(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hitch::db)
endforeach()
target_include_directories(test_store_schema PRIVATE ${PROJECT_SOURCE_DIR}/db/src)
target_link_libraries(test_store_schema PRIVATE SQLite::SQLite3)
target_compile_definitions(test_store_schema PRIVATE HITCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hitch_add_test(test_store_migration test_store_migration.cpp)
target_link_libraries(test_store_migration PRIVATE hitch::db SQLite::SQLite3)
target_include_directories(test_store_migration PRIVATE ${PROJECT_SOURCE_DIR}/db/src)
target_compile_definitions(test_store_migration PRIVATE HITCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_store_durability PRIVATE SQLite::SQLite3)

# kill -9 of a process writing through a StoreWriter.
add_executable(store_writer_child store_writer_child.cpp)
target_link_libraries(store_writer_child PRIVATE hitch::db GTest::gtest hitch::warnings)
target_include_directories(store_writer_child PRIVATE ${PROJECT_SOURCE_DIR}/tests)
hitch_add_test(test_store_crash test_store_crash.cpp)
target_link_libraries(test_store_crash PRIVATE hitch::db)
target_compile_definitions(test_store_crash
                           PRIVATE HITCH_STORE_WRITER_CHILD="$<TARGET_FILE:store_writer_child>")
add_dependencies(test_store_crash store_writer_child)
