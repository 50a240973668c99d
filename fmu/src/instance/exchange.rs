//! Model Exchange on the generic instance: the importer's solver sets the time and the
//! continuous states and reads the derivatives and the event indicator; the core
//! (`isolator_core::continuous`) takes the stick-slip decisions at the events.

use super::{error, failure, CallResult, Instance, Interface, State};
use isolator_core::continuous::{EVENT_INDICATOR_COUNT, STATE_COUNT};

/// What an event's update tells the importer (fmi2EventInfo, fmi3UpdateDiscreteStates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    /// The continuous states changed (a stopped mass's slip velocity is set to 0).
    pub values_changed: bool,
    /// The pulse end while the pulse lasts (s, instance time).
    pub next_event_time: Option<f64>,
}

impl Instance {
    /// Refuses a Model Exchange function on a co-simulation instance.
    pub fn model_exchange(&self) -> CallResult {
        match self.interface {
            Interface::ModelExchange => Ok(()),
            Interface::CoSimulation => error(
                "the instance is a co-simulation one; Model Exchange needs an instance made with \
                 fmi2Instantiate(fmi2ModelExchange) or fmi3InstantiateModelExchange",
            ),
        }
    }

    /// Checks a vector's length against the model's.
    fn length(n: usize, expected: usize, what: &str) -> CallResult {
        if n != expected {
            return error(format!("{n} {what} passed, but the model has {expected}"));
        }
        Ok(())
    }

    /// fmi2SetTime / fmi3SetTime: the time (s) the next rates and outputs are for.
    pub fn set_time(&mut self, t: f64) -> CallResult {
        self.model_exchange()?;
        if !t.is_finite() {
            return error(format!("time {t} s is not finite"));
        }
        let start = self.setup.start_time;
        self.simulator()?.set_time(t - start).map_err(|_| {
            failure(format!(
                "time {t} s is before the start time {start} s or more than {:e} s after it",
                isolator_core::MAX_TIME
            ))
        })
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        self.model_exchange()?;
        Self::length(x.len(), STATE_COUNT, "continuous states")?;
        let states: [f64; STATE_COUNT] = core::array::from_fn(|i| x[i]);
        self.simulator()?.set_continuous_states(&states).map_err(|_| {
            failure(format!(
                "continuous states {x:?} refused: each must be finite and within {:e}",
                isolator_core::params::MAX_MAGNITUDE
            ))
        })
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        self.model_exchange()?;
        Self::length(x.len(), STATE_COUNT, "continuous states")?;
        x.copy_from_slice(&self.simulator()?.continuous_states());
        Ok(())
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        self.model_exchange()?;
        Self::length(dx.len(), STATE_COUNT, "derivatives")?;
        dx.copy_from_slice(&self.simulator()?.derivatives());
        Ok(())
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        self.model_exchange()?;
        Self::length(z.len(), EVENT_INDICATOR_COUNT, "event indicators")?;
        z.copy_from_slice(&self.simulator()?.event_indicators());
        Ok(())
    }

    /// Nominal magnitudes of the states (the core's `Simulator::nominals`).
    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> CallResult {
        self.model_exchange()?;
        Self::length(nominals.len(), STATE_COUNT, "nominals")?;
        nominals.copy_from_slice(&self.simulator()?.nominals());
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        self.model_exchange()?;
        self.state = State::EventMode;
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.model_exchange()?;
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates: the stick-slip decision at the event
    /// (one pass decides it; no further iteration is needed). Returns what changed and the
    /// transition, if any (logged in `logEvents`).
    pub fn update_discrete_states(&mut self) -> CallResult<(EventInfo, Option<isolator_core::Event<f64>>)> {
        self.model_exchange()?;
        let start = self.setup.start_time;
        let sim = self.simulator()?;
        let event = sim.update_at_event();
        let info = EventInfo {
            values_changed: event.is_some(),
            next_event_time: sim.next_time_event().map(|t| t + start),
        };
        if let (Some(e), true) = (event, self.logging("logEvents")) {
            self.log(
                super::Status::Ok,
                "logEvents",
                &format!("t = {} s: {:?} -> {:?}", e.time + start, e.from, e.to),
            );
        }
        Ok((info, event))
    }

    /// fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep: an accepted point (the
    /// running peaks take it). Returns `enterEventMode`: true when a transition is due at this
    /// point though the importer took no event (see the core's `completed_integrator_step`).
    pub fn completed_integrator_step(&mut self) -> CallResult<bool> {
        self.model_exchange()?;
        Ok(self.simulator()?.completed_integrator_step())
    }
}
