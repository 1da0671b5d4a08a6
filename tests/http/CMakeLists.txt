# hitch::http tests. The Beast client is compiled once (hitch_http_test_client) so that the test
# files stay Beast-free; the server side is exercised on real sockets on 127.0.0.1, port 0.
add_library(hitch_http_test_client STATIC beast_client.cpp)
target_compile_features(hitch_http_test_client PUBLIC cxx_std_20)
target_include_directories(hitch_http_test_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitch_http_test_client PUBLIC Threads::Threads
                                             PRIVATE Boost::headers hitch::warnings)
# The same Beast configuration as hitch_http (one definition of Beast's inline functions).
target_compile_definitions(hitch_http_test_client PRIVATE BOOST_ASIO_NO_DEPRECATED
                                                          BOOST_BEAST_USE_STD_STRING_VIEW)

# Without sockets: values, JSON, target parsing, Host/Origin policies, options, the hub's queue.
hitch_add_test(test_http_values test_http_values.cpp)
target_link_libraries(test_http_values PRIVATE hitch::http nlohmann_json::nlohmann_json)
target_include_directories(test_http_values PRIVATE ${PROJECT_SOURCE_DIR}/server/http/src)

hitch_add_test(test_http_server test_http_server.cpp)
target_link_libraries(test_http_server PRIVATE hitch::http hitch_http_test_client
                                               nlohmann_json::nlohmann_json)

hitch_add_test(test_http_static test_http_static.cpp)
target_link_libraries(test_http_static PRIVATE hitch::http hitch_http_test_client
                                               nlohmann_json::nlohmann_json)

hitch_add_test(test_http_websocket test_http_websocket.cpp)
target_link_libraries(test_http_websocket PRIVATE hitch::http hitch_http_test_client
                                                  nlohmann_json::nlohmann_json)
