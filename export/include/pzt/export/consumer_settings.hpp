#pragma once
// Settings of the files' consumers that an export spec names: the ROS 2 distribution whose
// pid_controller reads the ros2 file, and the controller's displacement unit (LinuxCNC's
// machine units, ros2's joint unit). Apart from targets.hpp, which runs the consumers' laws
// on an ExportSpec, so that the spec (controller_export.hpp) does not include the laws.

#include <string>

#include "pzt/core/named_values.hpp"

namespace pzt {

enum class RosDistro { kHumble, kJazzy, kKilted };
constexpr RosDistro kDefaultRosDistro = RosDistro::kJazzy;  // the LTS most people run
inline constexpr NamedValue<RosDistro> kRosDistroNames[] = {
    {RosDistro::kHumble, "humble"}, {RosDistro::kJazzy, "jazzy"}, {RosDistro::kKilted, "kilted"}};
std::string RosDistroName(RosDistro distro);
RosDistro ParseRosDistro(const std::string& name);

// The controller's displacement unit: e_unit = LengthUnitPerMetre(u) * d * e_V.
enum class LengthUnit { kMetre, kMicrometre, kMillimetre, kInch };
inline constexpr NamedValue<LengthUnit> kLengthUnitNames[] = {{LengthUnit::kMetre, "m"},
                                                              {LengthUnit::kMicrometre, "um"},
                                                              {LengthUnit::kMillimetre, "mm"},
                                                              {LengthUnit::kInch, "inch"}};
std::string LengthUnitName(LengthUnit unit);
LengthUnit ParseLengthUnit(const std::string& name);
double LengthUnitPerMetre(LengthUnit unit);

}  // namespace pzt
