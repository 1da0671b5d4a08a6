// make_examples [DIR]: writes the example trajectories (examples.hpp) into DIR, by default the
// current directory. Run from the repository root as
//   ./build/tests/trajectory/make_examples deploy/examples
// after changing the generator; test_examples fails until the committed files match.

#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "examples.hpp"

int main(int argc, char** argv) {
  if (argc > 2 ||
      (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))) {
    std::cerr << "usage: make_examples [DIR]  (writes the example trajectories into DIR)\n";
    return argc > 2 ? 2 : 0;
  }
  try {
    const std::filesystem::path dir = argc == 2 ? argv[1] : ".";
    for (const hitch::examples::ExampleFile& file : hitch::examples::make_example_files()) {
      const std::filesystem::path path = dir / file.file_name;
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out << file.content;
      out.close();
      if (!out) {
        std::cerr << "make_examples: cannot write " << path.string() << "\n";
        return 1;
      }
      std::cout << path.string() << " (" << file.content.size() << " bytes)\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "make_examples: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
