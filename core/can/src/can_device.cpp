#include "vgt/can/can_device.hpp"

#include <QCanBus>
#include <QCanBusDevice>

namespace vgt::can {

Result<QCanBusDevice*> createCanDevice(const std::string& plugin, const std::string& interface,
                                       QObject* parent) {
  QString err;
  QCanBusDevice* device = QCanBus::instance()->createDevice(
      QString::fromStdString(plugin), QString::fromStdString(interface), &err);
  if (!device)
    return fail("cannot create CAN device '" + interface + "' with plugin '" + plugin +
                "': " + err.toStdString());
  device->setParent(parent);
  return device;
}

Result<> connectCanDevice(QCanBusDevice& device, const std::string& interface) {
  if (!device.connectDevice())
    return fail("cannot connect CAN device '" + interface +
                "': " + device.errorString().toStdString());
  return {};
}

}  // namespace vgt::can
