# CAN transports behind hitch::vio::CanTransport (transport.hpp): SocketCAN, socketpair, UDP in
# the cannelloni format, the fault injector, and URI parsing. Linux-only (sockets, ppoll).
target_sources(hitch_vio PRIVATE
  src/transport.cpp
  src/posix_io.cpp
  src/linux_can_frame.cpp
  src/socketpair_transport.cpp
  src/socketcan_transport.cpp
  src/cannelloni_format.cpp
  src/udp_transport.cpp
  src/fault_injector.cpp
  src/transport_uri.cpp)
