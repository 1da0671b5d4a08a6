# Transport tests: socketpair, UDP (in one process and across two), SocketCAN's clear failure on
# a kernel without CAN, URI parsing, and the fault injector's statistics.

# The second process of the UDP test: sends known frames, then echoes (udp_echo_peer.cpp).
add_executable(hitch_udp_echo_peer udp_echo_peer.cpp)
target_link_libraries(hitch_udp_echo_peer PRIVATE hitch::vio hitch::warnings)

hitch_add_test(test_transports test_transports.cpp)
target_link_libraries(test_transports PRIVATE hitch::vio Threads::Threads)
target_compile_definitions(test_transports
                           PRIVATE HITCH_UDP_ECHO_PEER="$<TARGET_FILE:hitch_udp_echo_peer>")
add_dependencies(test_transports hitch_udp_echo_peer)

hitch_add_test(test_fault_injector test_fault_injector.cpp)
target_link_libraries(test_fault_injector PRIVATE hitch::vio)
