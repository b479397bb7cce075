// Inside a backend's Encoder class: declares every Encoder method of commands.inc as an
// override, so that a backend's interface follows the list (a command added there is a compile
// error in each backend until it is implemented).
#define SQUALL_ENCODER_CALL(method, ...) void method(SQUALL_ENCODER_PARAMS(__VA_ARGS__)) override;
#include <squall/rhi/commands.inc>
