//! One control step as recorded: [`StepFrame`], borrowed from the engine, and
//! [`OwnedFrame`], the copy the recorder thread keeps, both generated from one field
//! list, so a value added to the frame is carried across threads without another edit.

use crate::controllers::ControlReport;
use crate::scene::ContactPoint;
use nalgebra::Vector3;

/// Declares [`StepFrame`] and [`OwnedFrame`] from one list: `copied` fields (`Copy`
/// values, the same in both) and `sliced` ones (`&'a [T]` in the frame, `Vec<T>` in
/// its owned copy, whose buffers are reused).
macro_rules! step_frame {
    (
        copied { $( $(#[doc = $cdoc:literal])* $c:ident: $ct:ty, )* }
        sliced { $( $(#[doc = $sdoc:literal])* $s:ident: [$st:ty], )* }
    ) => {
        /// One control step, as recorded (by default: t = 0, empty, the report `ok`).
        #[derive(Debug, Clone, Copy, Default)]
        pub struct StepFrame<'a> {
            $( $(#[doc = $cdoc])* pub $c: $ct, )*
            $( $(#[doc = $sdoc])* pub $s: &'a [$st], )*
        }

        /// A [`StepFrame`]'s numbers, owned (for the recorder thread).
        #[derive(Debug, Default, Clone)]
        pub struct OwnedFrame {
            $( $c: $ct, )*
            $( $s: Vec<$st>, )*
        }

        impl OwnedFrame {
            /// Holds `frame`'s numbers (the buffers reused).
            pub fn copy_from(&mut self, frame: &StepFrame) {
                $( self.$c = frame.$c; )*
                $( self.$s.clear(); self.$s.extend_from_slice(frame.$s); )*
            }

            /// The frame again.
            pub fn frame(&self) -> StepFrame<'_> {
                StepFrame { $( $c: self.$c, )* $( $s: &self.$s, )* }
            }
        }
    };
}

step_frame! {
    copied {
        /// Simulated time after the step (s).
        time: f64,
        /// The controller's report for the tick.
        report: ControlReport,
        /// The task's hand target, if it has one (m, world).
        hand_target: Option<Vector3<f64>>,
        /// The task's main error after the step (its `error_unit`).
        task_error: f64,
    }
    sliced {
        /// Joint positions read from the simulator (rad).
        q: [f64],
        /// Joint velocities read from the simulator (rad/s).
        qd: [f64],
        /// The command applied during the step (rad/s).
        command: [f64],
        /// Reward term names (the same order as `rewards`).
        reward_names: [&'static str],
        /// Reward values.
        rewards: [f64],
        /// Where the robot touches after the step (empty when nobody asked the simulator).
        contacts: [ContactPoint],
    }
}
