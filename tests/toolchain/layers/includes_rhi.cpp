// A technique source: it may include the rhi.
#include <squall/rhi/device.h>
