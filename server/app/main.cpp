/// \file
/// Entry point of the `hitch` executable; everything else is in cli.cpp.

#include "cli.hpp"

int main(int argc, char** argv) { return hitch::app::run_cli(argc, argv); }
