//! The one module with `unsafe`: a hand-written binding to the five-odd functions of libespeak-ng's C API
//! (`espeak-ng/speak_lib.h`, API revision 12, espeak-ng 1.51), loaded at run time so that a missing library is an
//! error that says how to install it, not a dynamic-linker failure at start-up.
#![allow(unsafe_code, reason = "FFI to libespeak-ng; every block carries a SAFETY comment")]

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_int, c_short, c_uint, c_void};

use libloading::Library;

use crate::EspeakError;

/// `espeak_AUDIO_OUTPUT::AUDIO_OUTPUT_SYNCHRONOUS`.
const AUDIO_OUTPUT_SYNCHRONOUS: c_int = 2;
/// `espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT`.
const INIT_OPTIONS: c_int = 0x0001 | 0x8000;
/// `espeakINITIALIZE_PHONEME_IPA`: phoneme events name the phoneme in IPA instead of espeak's mnemonic.
const INIT_PHONEME_IPA: c_int = 0x0002;
/// `espeak_POSITION_TYPE::POS_CHARACTER`.
const POS_CHARACTER: c_int = 1;
/// `espeakCHARS_UTF8`.
const CHARS_UTF8: c_uint = 1;
/// `espeakSSML`.
pub(crate) const SSML: c_uint = 0x10;
/// `espeak_PARAMETER::espeakRATE`.
const PARAM_RATE: c_int = 1;
/// `espeak_PARAMETER::espeakPITCH`.
const PARAM_PITCH: c_int = 3;

/// `espeak_EVENT_TYPE` values.
pub(crate) mod event_type {
    pub const LIST_TERMINATED: i32 = 0;
    pub const WORD: i32 = 1;
    pub const SENTENCE: i32 = 2;
    pub const MARK: i32 = 3;
    pub const END: i32 = 5;
    pub const MSG_TERMINATED: i32 = 6;
    pub const PHONEME: i32 = 7;
}

/// `union { int number; const char *name; char string[8]; }`.
#[repr(C)]
#[derive(Clone, Copy)]
union EventId {
    number: c_int,
    name: *const c_char,
    string: [u8; 8],
}

/// `espeak_EVENT` (40 bytes on 64-bit targets).
#[repr(C)]
#[derive(Clone, Copy)]
struct EspeakEvent {
    kind: c_int,
    unique_identifier: c_uint,
    text_position: c_int,
    length: c_int,
    audio_position: c_int,
    sample: c_int,
    user_data: *mut c_void,
    id: EventId,
}

const _: () = {
    assert!(size_of::<EspeakEvent>() == 40);
    assert!(std::mem::offset_of!(EspeakEvent, sample) == 20);
    assert!(std::mem::offset_of!(EspeakEvent, user_data) == 24);
    assert!(std::mem::offset_of!(EspeakEvent, id) == 32);
};

/// `espeak_VOICE`.
#[repr(C)]
struct EspeakVoice {
    name: *const c_char,
    languages: *const c_char,
    identifier: *const c_char,
    gender: u8,
    age: u8,
    variant: u8,
    xx1: u8,
    score: c_int,
    spare: *mut c_void,
}

const _: () = assert!(size_of::<EspeakVoice>() == 40);

type SynthCallback = unsafe extern "C" fn(*mut c_short, c_int, *mut EspeakEvent) -> c_int;

/// One event as espeak reported it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawEvent {
    pub kind: i32,
    pub text_position: i32,
    pub length: i32,
    pub audio_position_ms: i32,
    pub sample: i64,
    /// Phoneme mnemonic (PHONEME) or mark name (MARK).
    pub name: String,
}

/// A voice as espeak lists it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct VoiceInfo {
    /// The voice's name.
    pub name: String,
    /// The languages it speaks, most preferred first.
    pub languages: Vec<String>,
    /// Its file within espeak-ng-data/voices (what `--voice` also accepts).
    pub identifier: String,
    /// 0 none, 1 male, 2 female.
    pub gender: u8,
}

thread_local! {
    // Filled by the callback during one synchronous espeak_Synth call on this thread.
    static COLLECT: RefCell<Option<(Vec<i16>, Vec<RawEvent>)>> = const { RefCell::new(None) };
}

unsafe extern "C" fn synth_callback(wav: *mut c_short, n: c_int, events: *mut EspeakEvent) -> c_int {
    COLLECT.with(|c| {
        let mut guard = c.borrow_mut();
        let Some((samples, evs)) = guard.as_mut() else {
            return;
        };
        if !wav.is_null() && n > 0 {
            // SAFETY: espeak passes `n` valid samples at `wav` for the duration of this call.
            let s = unsafe { std::slice::from_raw_parts(wav, n as usize) };
            samples.extend_from_slice(s);
        }
        if events.is_null() {
            return;
        }
        let mut p = events;
        loop {
            // SAFETY: the event list is an array terminated by an event of type LIST_TERMINATED; we stop there.
            let e = unsafe { *p };
            if e.kind == event_type::LIST_TERMINATED {
                break;
            }
            let name = match e.kind {
                event_type::PHONEME => {
                    // SAFETY: for PHONEME events the union holds `string[8]`, NUL-terminated unless all 8 bytes are used.
                    let bytes = unsafe { e.id.string };
                    let len = bytes.iter().position(|b| *b == 0).unwrap_or(8);
                    String::from_utf8_lossy(&bytes[..len]).into_owned()
                }
                event_type::MARK => {
                    // SAFETY: for MARK events the union holds a NUL-terminated UTF-8 name (or null).
                    let ptr = unsafe { e.id.name };
                    if ptr.is_null() {
                        String::new()
                    } else {
                        // SAFETY: non-null, NUL-terminated, valid for this callback.
                        unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned()
                    }
                }
                _ => String::new(),
            };
            evs.push(RawEvent {
                kind: e.kind,
                text_position: e.text_position,
                length: e.length,
                audio_position_ms: e.audio_position,
                sample: e.sample as i64,
                name,
            });
            // SAFETY: not past the terminator yet, so the next element exists.
            p = unsafe { p.add(1) };
        }
    });
    0
}

/// The loaded library and its functions. espeak-ng is process-global C state: the owner (crate::engine) keeps
/// this behind a mutex and initialises it once per process.
pub(crate) struct Espeak {
    _lib: Library,
    sample_rate: u32,
    set_voice_by_name: unsafe extern "C" fn(*const c_char) -> c_int,
    set_parameter: unsafe extern "C" fn(c_int, c_int, c_int) -> c_int,
    synth: unsafe extern "C" fn(*const c_void, usize, c_uint, c_int, c_uint, c_uint, *mut c_uint, *mut c_void) -> c_int,
    synchronize: unsafe extern "C" fn() -> c_int,
    list_voices: unsafe extern "C" fn(*mut EspeakVoice) -> *const *const EspeakVoice,
    initialize: unsafe extern "C" fn(c_int, c_int, *const c_char, c_int) -> c_int,
    set_callback: unsafe extern "C" fn(SynthCallback),
    /// Whether phoneme events currently carry IPA (espeak's option is set at initialisation only).
    ipa_events: bool,
}

// SAFETY: the function pointers and the library handle may move between threads; every call goes through the
// engine's mutex, so espeak's global state is never touched from two threads at once.
unsafe impl Send for Espeak {}

fn missing(library: &str, why: String) -> EspeakError {
    EspeakError::EspeakMissing {
        library: library.to_owned(),
        why,
    }
}

/// Loads `library` and resolves the functions hypoface needs, without initialising espeak.
pub(crate) fn probe(library: &str) -> Result<(), EspeakError> {
    // SAFETY: as in `Espeak::load`.
    let lib = unsafe { Library::new(library) }.map_err(|e| missing(library, e.to_string()))?;
    for name in [
        &b"espeak_Initialize\0"[..],
        b"espeak_Synth\0",
        b"espeak_SetSynthCallback\0",
    ] {
        // SAFETY: only looks the symbol up; it is not called.
        unsafe { lib.get::<*const c_void>(name) }.map_err(|e| missing(library, e.to_string()))?;
    }
    Ok(())
}

impl Espeak {
    /// Loads `library` (e.g. `libespeak-ng.so.1`) and initialises it for synchronous synthesis with phoneme events.
    pub(crate) fn load(library: &str) -> Result<Espeak, EspeakError> {
        // SAFETY: loading libespeak-ng runs its (trivial) ELF constructors; the library is a plain C library.
        let lib = unsafe { Library::new(library) }.map_err(|e| missing(library, e.to_string()))?;
        macro_rules! sym {
            ($name:literal) => {{
                // SAFETY: the symbol's C signature in speak_lib.h matches the Rust type it is bound to here.
                let s = unsafe { lib.get($name) }.map_err(|e| missing(library, e.to_string()))?;
                *s
            }};
        }
        let initialize: unsafe extern "C" fn(c_int, c_int, *const c_char, c_int) -> c_int =
            sym!(b"espeak_Initialize\0");
        let set_callback: unsafe extern "C" fn(SynthCallback) = sym!(b"espeak_SetSynthCallback\0");
        let e = Espeak {
            set_voice_by_name: sym!(b"espeak_SetVoiceByName\0"),
            set_parameter: sym!(b"espeak_SetParameter\0"),
            synth: sym!(b"espeak_Synth\0"),
            synchronize: sym!(b"espeak_Synchronize\0"),
            list_voices: sym!(b"espeak_ListVoices\0"),
            initialize,
            set_callback,
            ipa_events: false,
            sample_rate: 0,
            _lib: lib,
        };
        // SAFETY: called once per process (the engine guarantees it) with a null data path (the default
        // espeak-ng-data) and DONT_EXIT, so missing data returns -1 instead of exiting.
        let rate = unsafe { initialize(AUDIO_OUTPUT_SYNCHRONOUS, 500, std::ptr::null(), INIT_OPTIONS) };
        if rate <= 0 {
            return Err(missing(
                library,
                "espeak_Initialize failed: the voice data (espeak-ng-data) is missing".into(),
            ));
        }
        // SAFETY: `synth_callback` has the `t_espeak_callback` signature and lives for the whole program.
        unsafe { set_callback(synth_callback) };
        Ok(Espeak {
            sample_rate: rate as u32,
            ..e
        })
    }

    /// Makes phoneme events name phonemes in IPA (`true`) or by espeak's mnemonic (`false`). espeak-ng reads this
    /// option only in `espeak_Initialize`, so a change initialises it again (under 1 ms: the phoneme tables are
    /// reloaded); the voice and its parameters must be selected again afterwards.
    pub(crate) fn set_ipa_events(&mut self, ipa: bool) -> Result<(), EspeakError> {
        if self.ipa_events == ipa {
            return Ok(());
        }
        let options = INIT_OPTIONS | if ipa { INIT_PHONEME_IPA } else { 0 };
        // SAFETY: as in `load`; espeak-ng supports initialising again (it frees and reloads its data), and the
        // engine's mutex guarantees no synthesis is running.
        let rate = unsafe { (self.initialize)(AUDIO_OUTPUT_SYNCHRONOUS, 500, std::ptr::null(), options) };
        if rate <= 0 {
            return Err(EspeakError::Synthesis(
                "espeak_Initialize failed when switching phoneme names".into(),
            ));
        }
        // SAFETY: as in `load`.
        unsafe { (self.set_callback)(synth_callback) };
        self.ipa_events = ipa;
        Ok(())
    }

    pub(crate) fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Every installed voice.
    pub(crate) fn voices(&self) -> Vec<VoiceInfo> {
        let mut out = Vec::new();
        // SAFETY: a null spec lists all voices; the result is a NULL-terminated array owned by espeak, valid until
        // the next call, which the engine's mutex rules out while we read it.
        let list = unsafe { (self.list_voices)(std::ptr::null_mut()) };
        if list.is_null() {
            return out;
        }
        let mut i = 0;
        loop {
            // SAFETY: within the NULL-terminated array.
            let v = unsafe { *list.add(i) };
            if v.is_null() {
                break;
            }
            // SAFETY: a valid espeak_VOICE from the list.
            let v = unsafe { &*v };
            let cstr = |p: *const c_char| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: espeak's strings are NUL-terminated.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            };
            let mut languages = Vec::new();
            if !v.languages.is_null() {
                let mut p = v.languages;
                loop {
                    // SAFETY: the list is (priority byte, NUL-terminated name)* then a zero byte.
                    let priority = unsafe { *p };
                    if priority == 0 {
                        break;
                    }
                    // SAFETY: after the priority byte comes a NUL-terminated name.
                    let name = unsafe { CStr::from_ptr(p.add(1)) };
                    let len = name.to_bytes().len();
                    languages.push(name.to_string_lossy().into_owned());
                    // SAFETY: skip priority, name and its NUL: still within the list.
                    p = unsafe { p.add(len + 2) };
                }
            }
            out.push(VoiceInfo {
                name: cstr(v.name),
                languages,
                identifier: cstr(v.identifier),
                gender: v.gender,
            });
            i += 1;
        }
        out
    }

    /// Selects a voice by name, identifier or language. False when espeak does not know it.
    pub(crate) fn set_voice(&self, name: &str) -> bool {
        let Ok(c) = CString::new(name) else {
            return false;
        };
        // SAFETY: a valid NUL-terminated string for the duration of the call.
        unsafe { (self.set_voice_by_name)(c.as_ptr()) == 0 }
    }

    /// Sets rate (words per minute) and pitch (0–100).
    pub(crate) fn set_rate_pitch(&self, rate_wpm: i32, pitch: i32) {
        // SAFETY: plain integer parameters.
        unsafe {
            (self.set_parameter)(PARAM_RATE, rate_wpm, 0);
            (self.set_parameter)(PARAM_PITCH, pitch, 0);
        }
    }

    /// Synthesizes `text` synchronously: all samples and events of this call.
    pub(crate) fn synth(&self, text: &str, flags: c_uint) -> Result<(Vec<i16>, Vec<RawEvent>), EspeakError> {
        let c = CString::new(text).map_err(|_| EspeakError::InvalidText("the text contains a NUL character".into()))?;
        COLLECT.with(|col| *col.borrow_mut() = Some((Vec::new(), Vec::new())));
        // SAFETY: `c` outlives the synchronous call; size includes the NUL; the callback only touches this thread's
        // COLLECT slot, and synchronous mode runs it on this thread before espeak_Synth returns.
        let rc = unsafe {
            (self.synth)(
                c.as_ptr().cast(),
                c.as_bytes_with_nul().len(),
                0,
                POS_CHARACTER,
                0,
                CHARS_UTF8 | flags,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
        // SAFETY: no arguments; waits for (already finished) synthesis.
        unsafe { (self.synchronize)() };
        let collected = COLLECT.with(|col| col.borrow_mut().take()).unwrap_or_default();
        if rc != 0 {
            return Err(EspeakError::Synthesis(format!("espeak_Synth returned {rc}")));
        }
        Ok(collected)
    }
}
