#pragma once
// Creating and connecting a QCanBusDevice, for the CAN master and the drive emulator alike, with
// the operator's message when it fails. Call on the bus thread that will own the device.

#include "vgt/result.hpp"

#include <string>

class QCanBusDevice;
class QObject;

namespace vgt::can {

// The device of Qt SerialBus `plugin` ("socketcan", "virtualcan", ...) for `interface`, a child
// of `parent` (the bus thread's context). Not connected yet.
Result<QCanBusDevice*> createCanDevice(const std::string& plugin, const std::string& interface,
                                       QObject* parent);

// Starts connecting `device`; ConnectedState follows through stateChanged.
Result<> connectCanDevice(QCanBusDevice& device, const std::string& interface);

}  // namespace vgt::can
