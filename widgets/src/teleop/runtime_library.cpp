#include "runtime_library.hpp"

#include "sdl_api.hpp"
#include "spnav_api.hpp"

namespace vgt::gui {

RuntimeLibrary::RuntimeLibrary(const char* name, int version, const char* overrideVariable) {
  const QString path = qEnvironmentVariable(overrideVariable);
  if (path.isEmpty())
    library_.setFileNameAndVersion(QString::fromLatin1(name), version);
  else
    library_.setFileName(path);
  loaded_ = library_.load();
  if (!loaded_) error_ = library_.errorString();
}

bool loadSdlApi(SdlApi& a, QString& why) {
  RuntimeLibrary library("SDL2-2.0", 0, "VGT_SDL2_LIBRARY");
  const bool ok = library.loaded() && library.resolve(a.setHint, "SDL_SetHint") &&
                  library.resolve(a.initSubSystem, "SDL_InitSubSystem") &&
                  library.resolve(a.quitSubSystem, "SDL_QuitSubSystem") &&
                  library.resolve(a.getError, "SDL_GetError") &&
                  library.resolve(a.gameControllerEventState, "SDL_GameControllerEventState") &&
                  library.resolve(a.joystickEventState, "SDL_JoystickEventState") &&
                  library.resolve(a.gameControllerUpdate, "SDL_GameControllerUpdate") &&
                  library.resolve(a.numJoysticks, "SDL_NumJoysticks") &&
                  library.resolve(a.isGameController, "SDL_IsGameController") &&
                  library.resolve(a.gameControllerOpen, "SDL_GameControllerOpen") &&
                  library.resolve(a.gameControllerClose, "SDL_GameControllerClose") &&
                  library.resolve(a.gameControllerGetAttached, "SDL_GameControllerGetAttached") &&
                  library.resolve(a.gameControllerName, "SDL_GameControllerName") &&
                  library.resolve(a.gameControllerGetAxis, "SDL_GameControllerGetAxis") &&
                  library.resolve(a.gameControllerGetButton, "SDL_GameControllerGetButton");
  if (!ok) why = library.error();
  return ok;
}

bool loadSpnavApi(SpnavApi& a, QString& why) {
  RuntimeLibrary library("spnav", 0, "VGT_SPNAV_LIBRARY");
  const bool ok = library.loaded() && library.resolve(a.open, "spnav_open") &&
                  library.resolve(a.close, "spnav_close") && library.resolve(a.fd, "spnav_fd") &&
                  library.resolve(a.pollEvent, "spnav_poll_event") &&
                  library.resolve(a.protocol, "spnav_protocol");
  if (!ok) why = library.error();
  return ok;
}

}  // namespace vgt::gui
