//! Offscreen rendering with MuJoCo's own renderer (`mjr_*`) into an OSMesa (Mesa software rasteriser)
//! OpenGL context: works headless, with no GPU and no display. libOSMesa is loaded at run time, so
//! everything else builds and runs without it; when it is missing, [`RenderError::NoOsMesa`] says what to
//! install (Debian: `libosmesa6`).
use mujoco_rs::mujoco_c::*;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use std::ffi::{c_void, CString};

const GL_RGBA: u32 = 0x1908;
const GL_UNSIGNED_BYTE: u32 = 0x1401;
/// Geoms the abstract scene can hold.
const MAX_SCENE_GEOMS: i32 = 2000;

type CreateContextExt = unsafe extern "C" fn(u32, i32, i32, i32, *mut c_void) -> *mut c_void;
type MakeCurrent = unsafe extern "C" fn(*mut c_void, *mut c_void, u32, i32, i32) -> u8;
type DestroyContext = unsafe extern "C" fn(*mut c_void);

/// Rendering failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    #[error("offscreen rendering needs libOSMesa ({0}); install it with `apt-get install libosmesa6`")]
    NoOsMesa(String),
    #[error("OSMesa could not create or bind a {width}x{height} OpenGL context")]
    Context { width: i32, height: i32 },
    #[error("no camera named '{0}' in the scene")]
    NoCamera(String),
    #[error("{width}x{height} exceeds the scene's offscreen buffer {max_width}x{max_height} (visual/global offwidth/offheight)")]
    TooLarge { width: i32, height: i32, max_width: i32, max_height: i32 },
}

/// An OSMesa context plus MuJoCo's scene and render context, rendering one fixed camera.
pub struct OffscreenRenderer {
    _lib: libloading::Library,
    make_current: MakeCurrent,
    destroy: DestroyContext,
    gl_context: *mut c_void,
    gl_buffer: Vec<u8>,
    scene: Box<mjvScene>,
    context: Box<mjrContext>,
    camera: mjvCamera,
    option: mjvOption,
    width: i32,
    height: i32,
    rgb: Vec<u8>,
}

fn load_osmesa() -> Result<libloading::Library, RenderError> {
    let mut last = String::new();
    for name in ["libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"] {
        // SAFETY: loading a system library whose initialisers are benign.
        match unsafe { libloading::Library::new(name) } {
            Ok(lib) => return Ok(lib),
            Err(e) => last = e.to_string(),
        }
    }
    Err(RenderError::NoOsMesa(last))
}

impl OffscreenRenderer {
    /// Creates a `width` x `height` renderer looking through the model's camera `camera`.
    ///
    /// # Errors
    /// Missing libOSMesa, context creation failure, unknown camera, or a size beyond the offscreen buffer.
    pub fn new(model: &MjModel, width: i32, height: i32, camera: &str) -> Result<Self, RenderError> {
        let vis = &model.ffi().vis.global;
        if width > vis.offwidth || height > vis.offheight {
            return Err(RenderError::TooLarge { width, height, max_width: vis.offwidth, max_height: vis.offheight });
        }
        let cam_id = model.name_to_id(MjtObjBase::mjOBJ_CAMERA, camera).ok_or_else(|| RenderError::NoCamera(camera.into()))?;
        let lib = load_osmesa()?;
        let sym = |e: libloading::Error| RenderError::NoOsMesa(e.to_string());
        // SAFETY: the symbols have these C signatures in every OSMesa release since 6.
        let (create, make_current, destroy) = unsafe {
            (
                *lib.get::<CreateContextExt>(b"OSMesaCreateContextExt\0").map_err(sym)?,
                *lib.get::<MakeCurrent>(b"OSMesaMakeCurrent\0").map_err(sym)?,
                *lib.get::<DestroyContext>(b"OSMesaDestroyContext\0").map_err(sym)?,
            )
        };
        let mut gl_buffer = vec![0u8; (width * height * 4) as usize];
        // SAFETY: plain C calls; the buffer outlives the context (both owned by Self).
        let gl_context = unsafe { create(GL_RGBA, 24, 8, 0, std::ptr::null_mut()) };
        if gl_context.is_null() || unsafe { make_current(gl_context, gl_buffer.as_mut_ptr().cast(), GL_UNSIGNED_BYTE, width, height) } == 0 {
            return Err(RenderError::Context { width, height });
        }
        // SAFETY: the structs are plain C data initialised by MuJoCo's default functions, with a current GL
        // context for mjr_makeContext.
        let (scene, context, camera, option) = unsafe {
            let mut scene: Box<mjvScene> = Box::new(std::mem::zeroed());
            let mut context: Box<mjrContext> = Box::new(std::mem::zeroed());
            let mut camera: mjvCamera = std::mem::zeroed();
            let mut option: mjvOption = std::mem::zeroed();
            mjv_defaultScene(scene.as_mut());
            mjv_makeScene(model.ffi(), scene.as_mut(), MAX_SCENE_GEOMS);
            mjr_defaultContext(context.as_mut());
            mjr_makeContext(model.ffi(), context.as_mut(), mjtFontScale::mjFONTSCALE_100 as i32);
            mjr_setBuffer(mjtFramebuffer::mjFB_OFFSCREEN as i32, context.as_mut());
            mjv_defaultCamera(&mut camera);
            camera.type_ = mjtCamera::mjCAMERA_FIXED as i32;
            camera.fixedcamid = cam_id as i32;
            mjv_defaultOption(&mut option);
            (scene, context, camera, option)
        };
        let rgb = vec![0u8; (width * height * 3) as usize];
        Ok(Self { _lib: lib, make_current, destroy, gl_context, gl_buffer, scene, context, camera, option, width, height, rgb })
    }

    /// Frame size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width as u32, self.height as u32)
    }

    /// Renders the current state with `caption` in the top-left corner; returns RGB rows, top row first.
    /// Binds this renderer's context first, so that several renderers can take turns on one thread.
    pub fn render<M: ModelType>(&mut self, data: &mut MjData<M>, caption: &str) -> &[u8] {
        let viewport = mjrRect { left: 0, bottom: 0, width: self.width, height: self.height };
        let text = CString::new(caption.replace('\0', " ")).expect("no interior NUL");
        let model: *const mjModel = data.model().ffi();
        // SAFETY: model/data are live; the context and its buffer are owned by self, and binding them makes
        // the context current on this thread for the calls that follow.
        unsafe {
            (self.make_current)(self.gl_context, self.gl_buffer.as_mut_ptr().cast(), GL_UNSIGNED_BYTE, self.width, self.height);
            mjv_updateScene(model, data.ffi_mut(), &self.option, std::ptr::null(), &mut self.camera, mjtCatBit::mjCAT_ALL as i32, self.scene.as_mut());
            mjr_render(viewport, self.scene.as_mut(), self.context.as_ref());
            mjr_overlay(mjtFont::mjFONT_NORMAL as i32, mjtGridPos::mjGRID_TOPLEFT as i32, viewport, text.as_ptr(), std::ptr::null(), self.context.as_ref());
            mjr_readPixels(self.rgb.as_mut_ptr(), std::ptr::null_mut(), viewport, self.context.as_ref());
        }
        flip_rows(&mut self.rgb, self.width as usize * 3);
        &self.rgb
    }
}

/// OpenGL returns the bottom row first; images want the top row first.
fn flip_rows(pixels: &mut [u8], row: usize) {
    let rows = pixels.len() / row;
    for r in 0..rows / 2 {
        let (top, bottom) = pixels.split_at_mut((rows - 1 - r) * row);
        top[r * row..(r + 1) * row].swap_with_slice(&mut bottom[..row]);
    }
}

impl Drop for OffscreenRenderer {
    fn drop(&mut self) {
        // SAFETY: freeing what `new` allocated, in reverse order.
        unsafe {
            mjr_freeContext(self.context.as_mut());
            mjv_freeScene(self.scene.as_mut());
            (self.destroy)(self.gl_context);
        }
    }
}
