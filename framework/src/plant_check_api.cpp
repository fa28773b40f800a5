// Key functions of the plant-check interfaces: their type information lives in the framework
// library, so the kernel's dynamic_cast finds PlantCheck in any plugin library.
#include <hevsim/plant_check.hpp>

namespace hevsim {
PlantReport::~PlantReport() = default;
PlantCheck::~PlantCheck() = default;
}  // namespace hevsim
