"""The avatar in a browser: a local server streaming the runtime's keyframes to a page that
draws the runners (three.js, vendored; canvas 2-D fallback). See docs/viewer.md."""
from gaitfit.viewer._server import DEFAULT_PORT as DEFAULT_PORT
from gaitfit.viewer._server import MAX_MESSAGE_BYTES as MAX_MESSAGE_BYTES
from gaitfit.viewer._server import ViewerServer as ViewerServer
from gaitfit.viewer._server import allowed_origins as allowed_origins
from gaitfit.viewer._stream import KeyBatch as KeyBatch
from gaitfit.viewer._stream import StreamingRuntime as StreamingRuntime
from gaitfit.viewer._stream import StreamSpec as StreamSpec
from gaitfit.viewer._server import DEFAULT_MAX_CLIENTS as DEFAULT_MAX_CLIENTS
from gaitfit.viewer._server import LOOPBACK as LOOPBACK
from gaitfit.viewer._stream import DEFAULT_FPS as DEFAULT_FPS

THREE_VERSION = "0.170.0"   # static/three.module.min.js, from the npm package three@0.170.0 (MIT, THREE_LICENSE.txt)
