//! Downcasting the registries' entries ([`crate::views::Views`], [`crate::tools::Tools`]) to
//! their types, for the code and tests that know which one they want.

use std::any::Any;

/// `&dyn Any` of any `'static` type, so that a trait object of a trait with this bound can be
/// downcast without each implementation writing the two methods.
pub trait AsAny: Any {
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<T: Any> AsAny for T {
    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
