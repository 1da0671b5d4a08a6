# hitch::http: the generic HTTP/1.1 and WebSocket server (Boost.Beast, header-only). It knows
# nothing of hitch's domain: the application supplies the routes as a Handler and the live
# stream through a StreamHub. No Beast or Asio type appears in the public headers.
#
# Only http_session.cpp and ws_session.cpp include Beast (about 20 s each to compile), and
# http_server.cpp Asio (about 8 s); everything else (values, policies, static files, the hub's
# queues) is plain C++ of a second or two.
add_library(hitch_http STATIC
  src/http_server.cpp
  src/http_session.cpp
  src/message.cpp
  src/policy.cpp
  src/server_options.cpp
  src/server_state.cpp
  src/static_files.cpp
  src/stream_hub.cpp
  src/text.cpp
  src/ws_session.cpp
)
add_library(hitch::http ALIAS hitch_http)
target_compile_features(hitch_http PUBLIC cxx_std_20)
target_include_directories(hitch_http PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hitch_http PUBLIC Threads::Threads PRIVATE Boost::headers hitch::warnings)
# Asio without its deprecated interfaces; Beast's string_view is std::string_view.
target_compile_definitions(hitch_http PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)
