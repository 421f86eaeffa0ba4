// Reads a spec through the installed Stabilis::core and prints its size.
#include <stabilis/model/spec.hpp>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    const stabilis::model::PlantSpec spec = stabilis::model::ReadPlantSpec(argv[1]);
    std::cout << spec.name << " " << spec.n() << " " << spec.m() << "\n";
    return spec.n() > 0 ? 0 : 1;
  } catch (const stabilis::InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
