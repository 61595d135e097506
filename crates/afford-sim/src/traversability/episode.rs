pub use self::inner::*;
mod inner {}
