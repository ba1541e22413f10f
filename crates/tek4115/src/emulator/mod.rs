//! A 4115B emulator: executes decoded [`crate::Command`]s on a 1280×1024, 8-bit-plane
//! framebuffer and renders the screen it would show. (Being built: see issue 3.)
