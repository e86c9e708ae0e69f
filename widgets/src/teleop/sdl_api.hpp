#pragma once
// SDL2's GameController functions, resolved at run time (QLibrary) instead of linked, so that
// the console starts, with buttons and keys, on a machine without libSDL2; the package
// declares it in Depends all the same. Types and constants come from SDL's headers.
//
// The library is libSDL2-2.0.so.0, or the file $VGT_SDL2_LIBRARY names (tests point it at a
// missing file). A process that already has SDL loaded (the tests' virtual joystick) gets
// that same instance.

#include <SDL.h>
#include <QString>

namespace vgt::gui {

struct SdlApi {
  decltype(&SDL_SetHint) setHint = nullptr;
  decltype(&SDL_InitSubSystem) initSubSystem = nullptr;
  decltype(&SDL_QuitSubSystem) quitSubSystem = nullptr;
  decltype(&SDL_GetError) getError = nullptr;
  decltype(&SDL_GameControllerEventState) gameControllerEventState = nullptr;
  decltype(&SDL_JoystickEventState) joystickEventState = nullptr;
  decltype(&SDL_GameControllerUpdate) gameControllerUpdate = nullptr;
  decltype(&SDL_NumJoysticks) numJoysticks = nullptr;
  decltype(&SDL_IsGameController) isGameController = nullptr;
  decltype(&SDL_GameControllerOpen) gameControllerOpen = nullptr;
  decltype(&SDL_GameControllerClose) gameControllerClose = nullptr;
  decltype(&SDL_GameControllerGetAttached) gameControllerGetAttached = nullptr;
  decltype(&SDL_GameControllerName) gameControllerName = nullptr;
  decltype(&SDL_GameControllerGetAxis) gameControllerGetAxis = nullptr;
  decltype(&SDL_GameControllerGetButton) gameControllerGetButton = nullptr;
};

// Opens the library (never closed again: QLibrary leaves it loaded) and fills `api`; false,
// with the reason in `why`, when the library or one of the functions is missing. Each device
// loads it when it is made, so the environment variable is read then.
bool loadSdlApi(SdlApi& api, QString& why);

}  // namespace vgt::gui
