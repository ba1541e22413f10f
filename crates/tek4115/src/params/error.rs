//! Why an encoder refused a value ([`EncodeError`]).

/// Why an encoder refused a value. Every variant is a value the wire format cannot carry, or
/// a command the stream's state does not allow.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    /// Integers are sign + 15-bit magnitude, so −32768 has no encoding.
    #[error("integer {0} is outside -32767..=32767")]
    IntegerOutOfRange(i32),
    /// xy coordinates are 12 bits.
    #[error("coordinate ({x}, {y}) is outside 0..=4095")]
    CoordinateOutOfRange {
        /// x as given.
        x: u16,
        /// y as given.
        y: u16,
    },
    /// Arrays are preceded by an integer count.
    #[error("array of {0} elements is longer than 32767")]
    ArrayTooLong(usize),
    /// A character array may only carry bytes 0x20..=0x7F (§1: a 7-bit stream; §7: no
    /// control bytes inside a command).
    #[error("character array byte {index} is 0x{byte:02X}, outside 0x20..=0x7F")]
    ControlInCharArray {
        /// Position in the array.
        index: usize,
        /// The byte.
        byte: u8,
    },
    /// A vector address outside vector and marker mode would be read as alpha text.
    #[error("VECTOR ADDRESS outside vector/marker mode (send GS or FS first)")]
    AddressOutsideVectorMode,
    /// Alpha text in vector or marker mode would be read as xy addresses.
    #[error("ALPHA TEXT in vector/marker mode (send US first)")]
    TextOutsideAlphaMode,
    /// Alpha text may only hold the bytes of [`is_alpha_text`], and at least one.
    #[error("ALPHA TEXT byte {index} is 0x{byte:02X}, not printable ASCII or BEL/BS/HT/LF/CR")]
    InvalidAlphaText {
        /// Position in the text.
        index: usize,
        /// The byte.
        byte: u8,
    },
    /// Empty alpha text writes no bytes and would not decode back.
    #[error("empty ALPHA TEXT")]
    EmptyAlphaText,
    /// An incremental plot byte outside incremental plot mode (send RS first).
    #[error("INCREMENTAL PLOT outside incremental plot mode (send RS first)")]
    IncrementalOutsideIncrementalMode,
    /// An incremental plot byte other than SP, P and the eight directions.
    #[error("INCREMENTAL PLOT byte 0x{0:02X} is not SP, P, A, B, D, E, F, H, I or J")]
    InvalidIncrementalByte(u8),
    /// A 4014 character size outside 0..=3 or line style outside 0..=23.
    #[error("{command} {value} is outside 0..={max}")]
    Invalid4014Code {
        /// The command's name.
        command: &'static str,
        /// The value given.
        value: u8,
        /// The largest value the escape can carry.
        max: u8,
    },
    /// An ANSI sequence that is empty, or whose first byte does not introduce one.
    #[error("IGNORED ANSI sequence {0:?} does not start with '[', ']' or 'P'")]
    InvalidAnsiSequence(Vec<u8>),
    /// Text or addresses right after an UNKNOWN command would be read as its parameters.
    #[error("{0} directly after an UNKNOWN command would be absorbed into its parameters")]
    AfterUnknown(&'static str),
    /// An UNKNOWN command's opcode or parameters contain ESC, GS, US or FS.
    #[error("UNKNOWN command contains the control byte 0x{0:02X} (ESC/GS/US/FS)")]
    SyncInUnknown(u8),
    /// A raster whose pixel array does not hold `width × height` values.
    #[error("raster of {width} × {height} elements has {pixels} pixel values")]
    InvalidRaster {
        /// Elements per row.
        width: u32,
        /// Rows.
        height: u32,
        /// Values in the pixel array.
        pixels: usize,
    },
    /// A raster position the 4115's pixel viewport cannot address.
    #[error("raster at ({left}, {bottom}) cannot be addressed as a pixel viewport")]
    RasterNotAddressable {
        /// Left screen pixel.
        left: u32,
        /// Bottom screen pixel.
        bottom: u32,
    },
    /// A colour-map entry the chosen colour coordinates cannot express.
    #[error("colour map entry {index}: colour coordinates {coordinates} cannot be written")]
    ColorCoordinates {
        /// The entry.
        index: usize,
        /// The SET COLOR MODE coordinate code.
        coordinates: i16,
    },
    /// A colour-map index the wire format cannot carry (entries are 16-bit integers).
    #[error("colour map entry {0} is beyond 32767")]
    ColorIndex(usize),
    /// A RUNLENGTH WRITE run the format cannot carry.
    #[error("runlength run: {0}")]
    Run(#[from] crate::pixel::PixelError),
    /// Writing the encoded bytes failed (the kind and the operating system's message are kept;
    /// `io::Error` itself is neither `Clone` nor `Eq`).
    #[error("cannot write the stream: {message}")]
    Write {
        /// What kind of failure.
        kind: std::io::ErrorKind,
        /// The error's message.
        message: String,
    },
}

impl From<std::io::Error> for EncodeError {
    fn from(e: std::io::Error) -> Self {
        Self::Write {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}
