#pragma once
// One shared library opened at run time for the teleoperation input (sdl_api.hpp,
// spnav_api.hpp): found by its soname, or at the path an environment variable names.

#include <QLibrary>
#include <QString>

namespace vgt::gui {

class RuntimeLibrary {
 public:
  // `name` and `version` as QLibrary takes them ("SDL2-2.0", 0 for libSDL2-2.0.so.0);
  // `overrideVariable`, when set in the environment, is the file to load instead.
  RuntimeLibrary(const char* name, int version, const char* overrideVariable);

  bool loaded() const { return loaded_; }
  const QString& error() const { return error_; }  // why it is not loaded, or a symbol missing

  // Resolves `symbol` into `fn`; a missing symbol is remembered in error().
  template <class Fn>
  bool resolve(Fn& fn, const char* symbol) {
    fn = reinterpret_cast<Fn>(library_.resolve(symbol));  // NOLINT: QLibrary's contract
    if (!fn && error_.isEmpty())
      error_ = QStringLiteral("%1 has no %2").arg(library_.fileName(), QString::fromLatin1(symbol));
    return fn != nullptr;
  }

 private:
  QLibrary library_;
  bool loaded_ = false;
  QString error_;
};

}  // namespace vgt::gui
