// Placeholder so that canyon_agent has a source until its code lands; remove it then.
namespace canyon::agent {}
