// Placeholder so that canyon_server has a source until its code lands; remove it then.
namespace canyon::server {}
