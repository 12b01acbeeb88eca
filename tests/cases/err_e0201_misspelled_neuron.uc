nueron cell              // error[E0201] col=1 note="did you mean 'neuron'"
